monte_carlo: 1
