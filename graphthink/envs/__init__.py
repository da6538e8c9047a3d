"""Environments GraphThink executes plans in: the symbolic ALFRED world (default) and backend adapters.

    from graphthink.envs.alfred import AlfredWorld
    world = AlfredWorld.from_floor_plan("FloorPlan1", seed=0)
"""
