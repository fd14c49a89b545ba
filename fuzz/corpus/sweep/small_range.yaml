name: range
seed: 5
monte_carlo: 1
scenario: {payload.type: ris}
grid:
  payload.elements: {start: 600, stop: 800, step: 100}
record: [gn_bits, layout, trajectory]
