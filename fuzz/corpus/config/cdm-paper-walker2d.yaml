algo: cdm
schedule:
  iteration_steps: 10000
