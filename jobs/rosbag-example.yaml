# ROS 1 bags: the sensor_msgs/PointCloud2 clouds of one topic a sequence, read one message at a
# time; ground truth from a geometry_msgs/PoseStamped or nav_msgs/Odometry topic of the bag (or
# a KITTI or TUM pose file), associated by the header stamps. Give the root on the command line:
#   debias run jobs/rosbag-example.yaml --set dataset.root=/data/bags
name: rosbag-example
output: results/rosbag-example
kappa: 10
dataset:
  kind: rosbag
  root: /path/to/bags
  # Tr: [12 numbers]                 # sensor -> ground-truth (vehicle) frame; identity when unset
  point_time: {unit: auto, reference: auto}   # Velodyne `time` (s), Ouster `t` (ns), Livox `timestamp`, ...
  rosbag:
    sequences:
      - {name: campus, bag: campus.bag, topic: /velodyne_points, pose_topic: /ground_truth}
      - {name: campus-poses, bag: campus2.bag, topic: /velodyne_points, poses: campus2.tum}
      - {name: street, bag: street.bag, topic: /os_cloud_node/points}   # no ground truth: a test sequence
stages:
  extract:
    eps_intensity: auto
    eps_planarity: auto
    target_fraction: 0.05
