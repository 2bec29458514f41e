a: &a ["lol","lol"]
b: &b [*a,*a,*a,*a]
c: &c [*b,*b,*b,*b]
d: [*c,*c,*c,*c]
