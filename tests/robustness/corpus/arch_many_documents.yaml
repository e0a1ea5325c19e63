dt: 1 ms
---
dt: 2 ms
