"""Scene builders (layer 4): the arm, the target, the cameras, added to a builder."""
