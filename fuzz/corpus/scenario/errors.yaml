uav:
  mas_kg: 3
seed: 1
seed: 2
---
seed: 3
