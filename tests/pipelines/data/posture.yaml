# A recorded human20 posture (rad): projected onto the eigengrasps and used as targets.
joints:
  index_mcp: 0.9
  index_pip: 0.8
  middle_mcp: 0.9
  middle_pip: 0.8
  ring_mcp: 0.8
  pinky_mcp: 0.7
  thumb_mcp: 0.6
