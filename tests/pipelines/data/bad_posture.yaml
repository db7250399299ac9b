joints:
  elbow: 0.3
