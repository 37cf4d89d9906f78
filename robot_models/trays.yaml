# Tray models used by waiter (hand-written URDFs next to this file).
#
# Tray frame: origin at the centre of the BOTTOM face of the base plate, x along the
# tray's long axis (the handles sit at the +x and -x ends), z up. The URDF root link
# `tray_link` is this frame (PyBullet's getBasePositionAndOrientation returns it).
#
# Field definitions (all lengths in metres, points in the tray frame):
#   urdf          file name relative to robot_models/
#   mass          total mass in kg (friction mu 1 on all faces)
#   handle_style  tab    = flat horizontal tab sticking out of the short wall, with an
#                          end lip (tray_mod of the cafe world)
#                 bridge = bar raised over the short wall on two posts
#   handle_width  the handle dimension the fingers close on: for tab, the tab's
#                 thickness in z (fingers closing vertically, thesis grasp orientation);
#                 for bridge, the bar's width in x (fingers closing along the tray's long
#                 axis on either side of the bar; the bar is only 0.005 thick in z)
#   handle_size   full box size [x, y, z] of the grasped part (tab / bridge bar)
#   handles       handle reference point per end = the OUTERMOST point of the handle
#                 along the long axis (|x| maximal), at the centre of the handle's
#                 cross-section in the two other axes. tray1: outer face of the end lip,
#                 y 0, z = tab centre. tray2: outer face of the bridge bar, y 0, z = bar
#                 centre. This is what an "outermost point" perception estimate targets.
#   grasp         where the centre between the closed fingers should be for a good grasp.
#                 tray1: middle of the free tab length between the short wall's outer
#                 face (0.18) and the lip's inner face (0.268), at tab centre height.
#                 tray2: centre of the bridge bar.
#   grasp_slide   how far the centre between the fingers may move from `grasp` along the
#                 long axis, either way, with the fingers (0.02 wide along it) still on the
#                 free part of the handle. tray1: free tab 0.18..0.268 (0.044 either side of
#                 the grasp) minus the finger's half width 0.010. tray2: 0 (the fingers
#                 close across the 0.01 bar).
#   grasp_minus_handle (implicit) = grasp - handles: constant offset a pick can apply to
#                 a detected handle point.
#
# Tray1's end lip, against the thesis (docs/fidelity.md, "Tray geometry"; issue 15).
# Until 2026-12-16 tray1.urdf had a 4 x 30 x 30 mm lip (x, y, z) centred on the tab (z
# 0.04..0.07) at BOTH ends, from the reference's "end lip 0.03 high at x +-0.27". Table 5's
# thesis rows (the thesis's outermost-point rule on a 1 cm voxel grid) say otherwise:
#   - left handle: computed z never above the handle, 1 to 27 mm below it in ~10 mm steps
#     (the voxel rows of a face ~30 mm tall hanging DOWN from the tab), x constant
#     (+4.8 mm, sd 0.1 mm: the face is at most ~1 cm wide in the tray's y, not 30 mm);
#   - right handle: z within +-1.6 mm, 4 mm outward in y: no lip face at that end.
# With the symmetric lips the thesis profile under cafe_thesis gave left 16.8 / right 18.1 mm
# mean 3D error (30 trials) where the thesis had 18.3 / 4.9. tray1.urdf now has ONE lip, at
# the -x end (the robot's left), 4 x 10 x 30 mm hanging from the tab top (z 0.03..0.06): the
# thesis profile gives left 11.1 / right 6.3 mm (max 23.1 / 9.6; thesis max 27.1 / 8.1), the
# thesis's pattern (left low in z, right within the gripper's slack). The +x handle point
# (0.272) is now the tab's free end instead of the lip's outer face, at the same place.
tray1:
  urdf: tray1.urdf
  mass: 0.33
  handle_style: tab
  handle_width: 0.010
  handle_size: [0.10, 0.01, 0.01]
  handles:
    plus_x: [0.272, 0.0, 0.055]
    minus_x: [-0.272, 0.0, 0.055]
  grasp:
    plus_x: [0.224, 0.0, 0.055]
    minus_x: [-0.224, 0.0, 0.055]
  grasp_slide: 0.034
tray2:
  urdf: tray2.urdf
  mass: 0.25
  handle_style: bridge
  handle_width: 0.010
  handle_size: [0.01, 0.10, 0.005]
  handles:
    plus_x: [0.18, 0.0, 0.0875]
    minus_x: [-0.18, 0.0, 0.0875]
  grasp:
    plus_x: [0.175, 0.0, 0.0875]
    minus_x: [-0.175, 0.0, 0.0875]
