a: &a ["ol"]
b: &b [*a,*a,*a,*a]
c: &c [*b,*c,*c]
