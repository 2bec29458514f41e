scenario: tiny
seed: 1
duration: 1
