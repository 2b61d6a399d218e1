# A circular obstacle in the (px, py) plane: the plan keeps its position outside
# radius + PlanRequest.obstacle_margin of the center.
float64 x
float64 y
float64 radius
