# The head-on crossing over a lossy, delayed network between the workers:
# every message between neighbours arrives 5 ticks (5 ms) late, and one in
# ten is lost (seeded). The distributed observer must still agree on the
# load's state, and the shield keep the person clear (its stop goes on the
# safety channel, not this network).
base: head_on.yaml
scenario: lossy_network
network:
  delay_ticks: 5
  drop_probability: 0.1
