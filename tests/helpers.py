"""Small scenes built in memory for the tests."""

from sarpath.scenario import parse_scene


def wall_scene(**changes):
    """A 20 x 10 x 4 m volume cut by a wall with one gap at y in [6, 9]."""
    data = {
        "name": "wall",
        "bounds": {"min": [0, 0, 0.5], "max": [20, 10, 3.5]},
        "start": [2, 3, 2],
        "goal": [18, 3, 2],
        "obstacles": [
            {"type": "box", "center": [10, 3, 2], "size": [0.4, 6, 4]},
            {"type": "box", "center": [10, 9.5, 2], "size": [0.4, 1, 4]},
        ],
        "planners": {"prm": {"n_samples": 150, "k_neighbours": 10}},
    }
    data.update(changes)
    return parse_scene(data, label="wall")


def caged_goal_scene():
    """The goal sits inside a closed cage: no path exists."""
    cage = [
        {"type": "box", "center": c, "size": s}
        for c, s in [
            ([15, 5, 0.75], [4, 4, 0.5]), ([15, 5, 3.25], [4, 4, 0.5]),
            ([13.25, 5, 2], [0.5, 4, 3]), ([16.75, 5, 2], [0.5, 4, 3]),
            ([15, 3.25, 2], [4, 0.5, 3]), ([15, 6.75, 2], [4, 0.5, 3]),
        ]
    ]
    return wall_scene(obstacles=cage, goal=[15, 5, 2])
