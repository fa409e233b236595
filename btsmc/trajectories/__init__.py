"""Position paths (`references.position`): hover, circle, figure-8 and minimum-snap waypoints,
as plain numeric functions of time with four derivatives (docs/trajectories.md)."""
