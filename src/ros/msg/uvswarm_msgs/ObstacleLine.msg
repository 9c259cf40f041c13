# A wall's face in the horizontal plane (agent::ObstacleLine).
geometry_msgs/Vector3 n_H          # unit normal in H, toward the observer
geometry_msgs/Point p_nearest_H    # observed point nearest to the observer, in H, m
