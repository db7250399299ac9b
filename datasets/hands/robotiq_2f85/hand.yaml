# Drafted by `eigengrasp hand new` from 2f85.xml (docs/ADD_A_HAND.md).
# The palm, the approach, the closing, the eigengrasps and the virtual contacts are guesses: check the
# render (hand.png) and the planning check, then edit what is wrong.
name: robotiq_2f85
description: 2f85.xml
palm_link: base
approach:
  origin: [0, 0, 0.130365]
  direction: [1.95584e-05, 0.00124225, 0.999999]
posture_joints: [left_driver_joint]
eigengrasps:
  normalize: false
  origin: [0.16]
  components:
    - name: close           # -0.2: open; 0.8: every flexion joint at its closing limit
      range: [-0.2, 0.8]
      values: [0.8]
closing: [1]
virtual_contacts:
  - {link: right_pad, position: [0, -0.00660564, 0.01875], normal: [0, -1, -0.000300773], mu: 1}
  - {link: left_pad, position: [0, -0.00660564, 0.01875], normal: [0, -1, -0.000300773], mu: 1}
soft_contacts:
  torsional_friction: 0.005
  links: [right_pad, right_silicone_pad, left_pad, left_silicone_pad]
