# The transforms of one /tf or /tf_static message, each a parent frame, a child frame and the child's pose in it.
geometry_msgs/TransformStamped[] transforms
