steps: 1e400
env: {name: reacher, cost: true}
schedule:
  warmup_steps: -1
