"""The position loop around the inner attitude-and-altitude controllers (`position_controller`,
docs/trajectories.md#the-position-loop): it turns the position path into the inner Reference."""
