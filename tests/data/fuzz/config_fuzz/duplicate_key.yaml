task: reach
seed: 1
seed: 2
