"""The in-process PyBullet world of the curiosity experiment: a Franka Panda pushing a cube, a cylinder and a ball.

``sim.panda.make_world`` builds a ``PandaWorld`` implementing ``dfc.adapters.world.World``; see ``docs/sim.md``.
"""
