task: reach
? [a, b]
: 1
