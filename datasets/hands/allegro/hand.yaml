# Drafted by `eigengrasp hand new` from right_hand.xml (docs/ADD_A_HAND.md).
# The palm, the approach, the closing, the eigengrasps and the virtual contacts are guesses: check the
# render (hand.png) and the planning check, then edit what is wrong.
name: allegro
description: right_hand.xml
palm_link: palm
approach:
  origin: [0.0217461, -0.00404864, -0.0501336]
  direction: [0.988114, -0.128858, -0.0838218]
posture_joints: [ffj0, ffj1, ffj2, ffj3, mfj0, mfj1, mfj2, mfj3, rfj0, rfj1, rfj2, rfj3, thj0, thj1, thj2, thj3]
eigengrasps:
  normalize: false
  origin: [0.282, 0.1652, 0.2026, 0.142, 0, 0.1652, 0.2026, 0.142, -0.282, 0.1652, 0.2026, 0.142, 0.4896, 0, 0.1776, 0.2142]
  components:
    - name: close           # -0.2: open; 0.8: every flexion joint at its closing limit
      range: [-0.2, 0.8]
      values: [-0.94, 1.806, 1.883, 1.845, 0, 1.806, 1.883, 1.845, 0.94, 1.806, 1.883, 1.845, 1.133, 0, 1.833, 1.881]
    - name: spread
      range: [-1, 1]
      values: [0, 0, 0, 0, -0.47, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
closing: [-1, 1, 1, 1, 0, 1, 1, 1, 1, 1, 1, 1, 1, 0, 1, 1]
virtual_contacts:
  - {link: ff_tip, position: [0.00957931, -0.00640464, 0.0313208], normal: [0.816219, -0.564803, 0.121589], mu: 1}
  - {link: ff_distal, position: [0.0098, -0.01375, 0.016], normal: [0.786045, -0.543923, 0.293737], mu: 0.5}
  - {link: mf_tip, position: [0.011255, 0.00224079, 0.0313177], normal: [0.968805, 0.205682, 0.138247], mu: 1}
  - {link: mf_distal, position: [0.0098, 0.01375, 0.016], normal: [0.919789, 0.195275, 0.340377], mu: 0.5}
  - {link: rf_tip, position: [0.00722761, 0.00941219, 0.0305728], normal: [0.676025, 0.728426, 0.111289], mu: 1}
  - {link: rf_distal, position: [0.0098, 0.01375, 0.016], normal: [0.658302, 0.70933, 0.25197], mu: 0.5}
  - {link: th_tip, position: [0.00646512, 0.00965885, 0.0453245], normal: [0.578603, 0.810197, 0.093807], mu: 1}
  - {link: th_distal, position: [0.0098, 0.01375, 0.0314], normal: [0.549562, 0.769532, 0.325272], mu: 0.5}
  - {link: palm, position: [0.0217461, -0.00404864, -0.0501336], normal: [0.988114, -0.128858, -0.0838218], mu: 0.5}
