<?xml version="1.0"?>
<!--
  DLR Hand II (four identical 3-DOF / 4-joint finger modules), right hand, as used in
  Borst, Fischer, Hirzinger, "Calculating hand configurations for precision and pinch grasps", IROS 2002.
  Written for pinchgrasp from the project research notes shared/research/dlr_hand2.md and dlr_hand2_model.json (the proposed parameter set).
  THIS IS A RECONSTRUCTION FROM PUBLIC SOURCES, NOT A DLR-RELEASED MODEL.

  UNITS: metres, radians (URDF convention); effort N*m, velocity rad/s.

  FRAMES
  * palm (root): the Golem/Justin right-hand frame. Origin at the hand mounting interface (wrist-flange side);
    +z from the wrist towards the finger bases, +x = palmar normal (the side the fingers flex towards),
    +y towards the thumb/index side. Right-handed.
  * f_base (fixed in palm): origin at the intersection of the abduction and proximal-flexion axes (bevel-gear base
    joint). At q = 0 the straight finger points along +x; +z is the palmar (flexion) side and the abduction axis.
    The fixed-joint rpy follows URDF: R = Rz(yaw) Ry(pitch) Rx(roll); it reproduces the JSON rotation_matrix to 1.2e-6.
  * f_knuckle, f_proximal: same origin as f_base; f_medial at +0.075 m, f_distal at a further +0.040 m along the
    finger x axis. Flexion axes are -y, so positive flexion moves the tip towards +z (the pad side).
  * Fingertip-sphere centre: (0.029, 0, 0) in f_distal; radius 0.014 (see the sidecar dlr_hand2.hand.toml).

  SOURCES (numbering of dlr_hand2.md)
  S1 DLR "Data sheet of DLR Hand II", https://www.dlr.de/rm-neu/en/desktopdefault.aspx/tabid-11671/6102_read-8922/
  S2 DLR Hand II overview page, https://www.dlr.de/rm-neu/en/desktopdefault.aspx/tabid-11671/6102_read-8921/
  S3 Sievers, Pitz, Baeuml, ICRA 2022 supplementary site, repo dlr-alr/dlr-tactile-manipulation
     (docs/_pages/hand.md, docs/assets/imgs/hand/hand_size.png @e5efd29d2faffa964c8ea0b746c124c41450b138)
  S4 Golem (Kopicki, Univ. Birmingham), repo RobotsLab/Golem @7548b645e823c308d818b9f9f5b7329f9f224a0b,
     packages/Plugin/Ctrl/DLRHandIISim/resources/GolemCtrlDLRHandIISim.xml (+ DLRHandII.cpp, RobotJustin files)

  WHAT IS MEASURED / PUBLIC-MODEL / ESTIMATE
  * Measured (published by DLR, several agreeing sources): proximal link 0.075 m (S1, S3, S4), medial link
    0.040 m (S1, S3, S4), joint order abduction -> proximal flexion (intersecting axes) -> medial -> distal (S3, S4),
    distal = medial 1:1 coupling (S1, S3, S4), both joint-limit sets (S1 and S3).
  * Public model, single unverified source (S4): the four finger-base poses in the palm, and the 0.029 m
    distal-joint-to-tip-centre offset.
  * Estimates: fingertip radius 0.014, tip end 0.043 m, every collision/visual shape (link cross-sections from the
    S4 collision boxes), the palm box (ESTIMATE from the S4 finger-base poses, see the palm link), joint effort.

  UNCERTAINTIES
  * Two joint-limit sets exist. Used here (proposed; S3 "physical limits" = S4, DLR 2022):
      abduction -30/+30 deg, proximal flexion -20/+86 deg, medial = distal -10/+105 deg.
    Alternative (S1 data sheet, 2001 hardware, "-55 deg" possibly a typo):
      abduction +-37 deg (+-0.645772), proximal -55/+75 deg (-0.959931/1.308997), medial = distal -20/+105 deg (-0.349066/1.832596).
  * Tip radius 0.014 (S4 distal bounds 0..0.043 m = 0.029 + 0.014) vs about 0.016 if S3's 4.5 cm from the distal
    joint to the tip end is taken literally with the same centre.
  * Finger-base poses come from one third-party model (S4, Justin-era hand; thumb in its fixed opposed pose);
    not checked against DLR drawings. Index-middle / middle-ring spacing 40.2 / 47.4 mm (uneven, unverified).
  * Palm DOF NOT MODELLED: S1 states a 13th DOF in the palm (thumb reconfiguration); no public axis, location or
    range exists. This model has 12 actuated DOF (+4 mimic joints), the thumb base fixed at the S4 pose.
  * S1/S3 hardware may differ (2001 hand vs Justin-era hands); finger kinematics are treated as identical.

  EFFORT / VELOCITY (ESTIMATES; URDF requires the attributes, no published joint torque was found)
  Derived from the S1 data-sheet actuator figures (read from the S1 page; these are not repeated in dlr_hand2.md):
  motors "11(24) mNm, 17,000 rpm for medial joint; 24(35) mNm, 6,000 rpm for proximal joint", Harmonic Drive 100:1
  (rated 1.8 Nm) on all joints, tooth belts 1.2:1 (proximal) and 2:1 (medial); "approximately 360 deg/s for each joint";
  "active force perpendicular to the stretched fingertip: 30 N".
  * proximal flexion and abduction: 24 mNm * 100 * 1.2 = 2.9 N*m (continuous motor torque; peak 35 mNm gives 4.2).
    The two base motors drive abduction and flexion together through the bevel-gear differential; the same value
    is used for abduction (estimate).
  * medial and (coupled) distal: 11 mNm * 100 * 2 = 2.2 N*m (peak 24 mNm gives 4.8).
    Cross-check: 30 N at the tip end (0.083 m from the medial axis, finger stretched) needs 2.5 N*m.
  * velocity: 360 deg/s = 6.283 rad/s for all joints (S1).

  INERTIALS: rough placeholders only (not for dynamics): each finger module 0.375 kg split over its links and the
  palm 0.300 kg, so that the hand totals S1's 1.8 kg (375 g per finger); centres and inertias are guesses.
-->
<robot name="dlr_hand2">
  <material name="palm_grey"><color rgba="0.6 0.6 0.65 1"/></material>
  <material name="finger_grey"><color rgba="0.35 0.35 0.4 1"/></material>
  <material name="tip_black"><color rgba="0.1 0.1 0.1 1"/></material>

  <!-- ROOT: palm frame (see header). Collision/visual: ESTIMATE, a box spanning the finger bases (no published
       palm drawing or dimensions exist; S1 gives none, S4's palm box, about 0.10 x 0.10 x 0.30 m, is too coarse).
       Derived from the S4 finger-base poses (shared/research/dlr_hand2.md section 4) and the proximal-link
       cross-section (36 mm, S4 boxes): across the palm (y) from 18 mm beyond the ring base (y = -0.0623) to 18 mm
       beyond the index base (y = 0.0236), i.e. one proximal half-width each side; along the hand (z) from the
       mounting interface (z = 0) to 0.090 m, 31 mm below the lowest base (ring, z = 0.1208) so that no proximal
       link, whose box corners reach 25.5 mm from the flexion axis, meets it over its flexion range; through the
       palm (x) 40 mm thick, centred on the mean x of the three finger bases (-0.0442). The thumb base (x = +0.050)
       stands off the palmar face (x = -0.024); its mounting arm is not modelled. Axis-aligned in the palm frame. -->
  <link name="palm">
    <visual>
      <origin xyz="-0.0442 -0.0193 0.045" rpy="0 0 0"/>
      <geometry><box size="0.040 0.122 0.090"/></geometry>
      <material name="palm_grey"/>
    </visual>
    <collision>
      <origin xyz="-0.0442 -0.0193 0.045" rpy="0 0 0"/>
      <geometry><box size="0.040 0.122 0.090"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="4e-4" ixy="0" ixz="0" iyy="4e-4" iyz="0" izz="4e-4"/>
    </inertial>
  </link>

  <!-- ==================== THUMB (thumb (identical finger module mounted opposed on the palm)) ==================== -->
  <!-- Base pose: public model S4 (unverified). Translation as in the JSON; rotation_matrix =
       [[0.54651, -0.200539, -0.813087], [0.028339, 0.974778, -0.22137], [0.836973, 0.097939, 0.538409]] ; rpy reproduces it to 1.2e-6. -->
  <joint name="thumb_base_joint" type="fixed">
    <parent link="palm"/>
    <child link="thumb_base"/>
    <origin xyz="0.050336 0.046195 0.093904" rpy="0.179937 -0.991728 0.051809"/>
  </joint>
  <!-- Base-joint housing (bevel gear), ESTIMATE: sphere r 0.015 at the axes' intersection. -->
  <link name="thumb_base">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="5e-6" ixy="0" ixz="0" iyy="5e-6" iyz="0" izz="5e-6"/>
    </inertial>
  </link>

  <!-- j1 abduction about +z (palm-fixed axis). Limits: proposed set (S3 = S4) +-30 deg; S1 alternative +-37 deg. -->
  <joint name="thumb_abduction" type="revolute">
    <parent link="thumb_base"/>
    <child link="thumb_knuckle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" effort="2.9" velocity="6.283"/>
  </joint>
  <!-- Knuckle (between the two intersecting base axes), ESTIMATE: cylinder r 0.015 along the flexion axis (y). -->
  <link name="thumb_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.015" length="0.030"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.015" length="0.030"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="3e-6" ixy="0" ixz="0" iyy="3e-6" iyz="0" izz="3e-6"/>
    </inertial>
  </link>

  <!-- j2 proximal flexion about -y through the same point. Limits: proposed -20/+86 deg; S1 alternative -55/+75 deg. -->
  <joint name="thumb_proximal_flexion" type="revolute">
    <parent link="thumb_knuckle"/>
    <child link="thumb_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.349066" upper="1.500983" effort="2.9" velocity="6.283"/>
  </joint>
  <!-- Proximal link 0.075 m (measured). Box cross-section 0.036 x 0.036 m: ESTIMATE (S4 box about 37 x 34 mm). -->
  <link name="thumb_proximal">
    <visual>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.075 0.036 0.036"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.075 0.036 0.036"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <mass value="0.18"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
  </link>

  <!-- j3 medial flexion about -y at +0.075 m (measured). Limits: proposed -10/+105 deg; S1 alternative -20/+105 deg. -->
  <joint name="thumb_medial_flexion" type="revolute">
    <parent link="thumb_proximal"/>
    <child link="thumb_medial"/>
    <origin xyz="0.075 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.174533" upper="1.832596" effort="2.2" velocity="6.283"/>
  </joint>
  <!-- Medial link 0.040 m (measured). Box cross-section 0.031 x 0.031 m: ESTIMATE (S4 box about 31 x 31 mm). -->
  <link name="thumb_medial">
    <visual>
      <origin xyz="0.020 0 0" rpy="0 0 0"/>
      <geometry><box size="0.040 0.031 0.031"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0.020 0 0" rpy="0 0 0"/>
      <geometry><box size="0.040 0.031 0.031"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="1.5e-5" iyz="0" izz="1.5e-5"/>
    </inertial>
  </link>

  <!-- j4 distal flexion about -y at a further +0.040 m, coupled 1:1 to j3 (S1, S3, S4). Same limits as j3. -->
  <joint name="thumb_distal_flexion" type="revolute">
    <parent link="thumb_medial"/>
    <child link="thumb_distal"/>
    <origin xyz="0.040 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.174533" upper="1.832596" effort="2.2" velocity="6.283"/>
    <mimic joint="thumb_medial_flexion" multiplier="1" offset="0"/>
  </joint>
  <!-- Distal link with hemispherical tip. Tip-sphere centre (0.029, 0, 0): public-model value (S4 reference point).
       Radius 0.014: ESTIMATE (S4 distal bounds 0..0.043 m with half-widths 12.5/14 mm; about 0.016 if S3's 4.5 cm
       is taken literally). Cylinder r 0.014 from the distal axis to the sphere centre + sphere r 0.014 (the
       Borst-style distal cylinder; S4 box half-width estimate 0.0135). Tip end at 0.043 m. -->
  <link name="thumb_distal">
    <visual>
      <origin xyz="0.0145 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.014" length="0.029"/></geometry>
      <material name="tip_black"/>
    </visual>
    <visual>
      <origin xyz="0.029 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.014"/></geometry>
      <material name="tip_black"/>
    </visual>
    <collision>
      <origin xyz="0.0145 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.014" length="0.029"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.029 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.014"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.045"/>
      <inertia ixx="6e-6" ixy="0" ixz="0" iyy="6e-6" iyz="0" izz="6e-6"/>
    </inertial>
  </link>

  <!-- ==================== INDEX (index finger (DLR: 'forefinger'/'tip finger')) ==================== -->
  <!-- Base pose: public model S4 (unverified). Translation as in the JSON; rotation_matrix =
       [[-0.199992, 0.142573, 0.969369], [-0.114941, -0.985939, 0.121296], [0.973032, -0.087162, 0.213568]] ; rpy reproduces it to 1.2e-6. -->
  <joint name="index_base_joint" type="fixed">
    <parent link="palm"/>
    <child link="index_base"/>
    <origin xyz="-0.048221 0.023579 0.131844" rpy="-0.387491 -1.338031 -2.619961"/>
  </joint>
  <!-- Base-joint housing (bevel gear), ESTIMATE: sphere r 0.015 at the axes' intersection. -->
  <link name="index_base">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="5e-6" ixy="0" ixz="0" iyy="5e-6" iyz="0" izz="5e-6"/>
    </inertial>
  </link>

  <!-- j1 abduction about +z (palm-fixed axis). Limits: proposed set (S3 = S4) +-30 deg; S1 alternative +-37 deg. -->
  <joint name="index_abduction" type="revolute">
    <parent link="index_base"/>
    <child link="index_knuckle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" effort="2.9" velocity="6.283"/>
  </joint>
  <!-- Knuckle (between the two intersecting base axes), ESTIMATE: cylinder r 0.015 along the flexion axis (y). -->
  <link name="index_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.015" length="0.030"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.015" length="0.030"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="3e-6" ixy="0" ixz="0" iyy="3e-6" iyz="0" izz="3e-6"/>
    </inertial>
  </link>

  <!-- j2 proximal flexion about -y through the same point. Limits: proposed -20/+86 deg; S1 alternative -55/+75 deg. -->
  <joint name="index_proximal_flexion" type="revolute">
    <parent link="index_knuckle"/>
    <child link="index_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.349066" upper="1.500983" effort="2.9" velocity="6.283"/>
  </joint>
  <!-- Proximal link 0.075 m (measured). Box cross-section 0.036 x 0.036 m: ESTIMATE (S4 box about 37 x 34 mm). -->
  <link name="index_proximal">
    <visual>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.075 0.036 0.036"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.075 0.036 0.036"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <mass value="0.18"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
  </link>

  <!-- j3 medial flexion about -y at +0.075 m (measured). Limits: proposed -10/+105 deg; S1 alternative -20/+105 deg. -->
  <joint name="index_medial_flexion" type="revolute">
    <parent link="index_proximal"/>
    <child link="index_medial"/>
    <origin xyz="0.075 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.174533" upper="1.832596" effort="2.2" velocity="6.283"/>
  </joint>
  <!-- Medial link 0.040 m (measured). Box cross-section 0.031 x 0.031 m: ESTIMATE (S4 box about 31 x 31 mm). -->
  <link name="index_medial">
    <visual>
      <origin xyz="0.020 0 0" rpy="0 0 0"/>
      <geometry><box size="0.040 0.031 0.031"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0.020 0 0" rpy="0 0 0"/>
      <geometry><box size="0.040 0.031 0.031"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="1.5e-5" iyz="0" izz="1.5e-5"/>
    </inertial>
  </link>

  <!-- j4 distal flexion about -y at a further +0.040 m, coupled 1:1 to j3 (S1, S3, S4). Same limits as j3. -->
  <joint name="index_distal_flexion" type="revolute">
    <parent link="index_medial"/>
    <child link="index_distal"/>
    <origin xyz="0.040 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.174533" upper="1.832596" effort="2.2" velocity="6.283"/>
    <mimic joint="index_medial_flexion" multiplier="1" offset="0"/>
  </joint>
  <!-- Distal link with hemispherical tip. Tip-sphere centre (0.029, 0, 0): public-model value (S4 reference point).
       Radius 0.014: ESTIMATE (S4 distal bounds 0..0.043 m with half-widths 12.5/14 mm; about 0.016 if S3's 4.5 cm
       is taken literally). Cylinder r 0.014 from the distal axis to the sphere centre + sphere r 0.014 (the
       Borst-style distal cylinder; S4 box half-width estimate 0.0135). Tip end at 0.043 m. -->
  <link name="index_distal">
    <visual>
      <origin xyz="0.0145 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.014" length="0.029"/></geometry>
      <material name="tip_black"/>
    </visual>
    <visual>
      <origin xyz="0.029 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.014"/></geometry>
      <material name="tip_black"/>
    </visual>
    <collision>
      <origin xyz="0.0145 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.014" length="0.029"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.029 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.014"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.045"/>
      <inertia ixx="6e-6" ixy="0" ixz="0" iyy="6e-6" iyz="0" izz="6e-6"/>
    </inertial>
  </link>

  <!-- ==================== MIDDLE (middle finger) ==================== -->
  <!-- Base pose: public model S4 (unverified). Translation as in the JSON; rotation_matrix =
       [[-0.199992, 0.142573, 0.969369], [-0.114941, -0.985939, 0.121296], [0.973032, -0.087162, 0.213568]] ; rpy reproduces it to 1.2e-6. -->
  <joint name="middle_base_joint" type="fixed">
    <parent link="palm"/>
    <child link="middle_base"/>
    <origin xyz="-0.046913 -0.016252 0.1263" rpy="-0.387491 -1.338031 -2.619961"/>
  </joint>
  <!-- Base-joint housing (bevel gear), ESTIMATE: sphere r 0.015 at the axes' intersection. -->
  <link name="middle_base">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="5e-6" ixy="0" ixz="0" iyy="5e-6" iyz="0" izz="5e-6"/>
    </inertial>
  </link>

  <!-- j1 abduction about +z (palm-fixed axis). Limits: proposed set (S3 = S4) +-30 deg; S1 alternative +-37 deg. -->
  <joint name="middle_abduction" type="revolute">
    <parent link="middle_base"/>
    <child link="middle_knuckle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" effort="2.9" velocity="6.283"/>
  </joint>
  <!-- Knuckle (between the two intersecting base axes), ESTIMATE: cylinder r 0.015 along the flexion axis (y). -->
  <link name="middle_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.015" length="0.030"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.015" length="0.030"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="3e-6" ixy="0" ixz="0" iyy="3e-6" iyz="0" izz="3e-6"/>
    </inertial>
  </link>

  <!-- j2 proximal flexion about -y through the same point. Limits: proposed -20/+86 deg; S1 alternative -55/+75 deg. -->
  <joint name="middle_proximal_flexion" type="revolute">
    <parent link="middle_knuckle"/>
    <child link="middle_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.349066" upper="1.500983" effort="2.9" velocity="6.283"/>
  </joint>
  <!-- Proximal link 0.075 m (measured). Box cross-section 0.036 x 0.036 m: ESTIMATE (S4 box about 37 x 34 mm). -->
  <link name="middle_proximal">
    <visual>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.075 0.036 0.036"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.075 0.036 0.036"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <mass value="0.18"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
  </link>

  <!-- j3 medial flexion about -y at +0.075 m (measured). Limits: proposed -10/+105 deg; S1 alternative -20/+105 deg. -->
  <joint name="middle_medial_flexion" type="revolute">
    <parent link="middle_proximal"/>
    <child link="middle_medial"/>
    <origin xyz="0.075 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.174533" upper="1.832596" effort="2.2" velocity="6.283"/>
  </joint>
  <!-- Medial link 0.040 m (measured). Box cross-section 0.031 x 0.031 m: ESTIMATE (S4 box about 31 x 31 mm). -->
  <link name="middle_medial">
    <visual>
      <origin xyz="0.020 0 0" rpy="0 0 0"/>
      <geometry><box size="0.040 0.031 0.031"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0.020 0 0" rpy="0 0 0"/>
      <geometry><box size="0.040 0.031 0.031"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="1.5e-5" iyz="0" izz="1.5e-5"/>
    </inertial>
  </link>

  <!-- j4 distal flexion about -y at a further +0.040 m, coupled 1:1 to j3 (S1, S3, S4). Same limits as j3. -->
  <joint name="middle_distal_flexion" type="revolute">
    <parent link="middle_medial"/>
    <child link="middle_distal"/>
    <origin xyz="0.040 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.174533" upper="1.832596" effort="2.2" velocity="6.283"/>
    <mimic joint="middle_medial_flexion" multiplier="1" offset="0"/>
  </joint>
  <!-- Distal link with hemispherical tip. Tip-sphere centre (0.029, 0, 0): public-model value (S4 reference point).
       Radius 0.014: ESTIMATE (S4 distal bounds 0..0.043 m with half-widths 12.5/14 mm; about 0.016 if S3's 4.5 cm
       is taken literally). Cylinder r 0.014 from the distal axis to the sphere centre + sphere r 0.014 (the
       Borst-style distal cylinder; S4 box half-width estimate 0.0135). Tip end at 0.043 m. -->
  <link name="middle_distal">
    <visual>
      <origin xyz="0.0145 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.014" length="0.029"/></geometry>
      <material name="tip_black"/>
    </visual>
    <visual>
      <origin xyz="0.029 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.014"/></geometry>
      <material name="tip_black"/>
    </visual>
    <collision>
      <origin xyz="0.0145 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.014" length="0.029"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.029 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.014"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.045"/>
      <inertia ixx="6e-6" ixy="0" ixz="0" iyy="6e-6" iyz="0" izz="6e-6"/>
    </inertial>
  </link>

  <!-- ==================== RING (ring finger) ==================== -->
  <!-- Base pose: public model S4 (unverified). Translation as in the JSON; rotation_matrix =
       [[-0.199992, 0.142573, 0.969369], [-0.114941, -0.985939, 0.121296], [0.973032, -0.087162, 0.213568]] ; rpy reproduces it to 1.2e-6. -->
  <joint name="ring_base_joint" type="fixed">
    <parent link="palm"/>
    <child link="ring_base"/>
    <origin xyz="-0.037441 -0.062333 0.12081" rpy="-0.387491 -1.338031 -2.619961"/>
  </joint>
  <!-- Base-joint housing (bevel gear), ESTIMATE: sphere r 0.015 at the axes' intersection. -->
  <link name="ring_base">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="5e-6" ixy="0" ixz="0" iyy="5e-6" iyz="0" izz="5e-6"/>
    </inertial>
  </link>

  <!-- j1 abduction about +z (palm-fixed axis). Limits: proposed set (S3 = S4) +-30 deg; S1 alternative +-37 deg. -->
  <joint name="ring_abduction" type="revolute">
    <parent link="ring_base"/>
    <child link="ring_knuckle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" effort="2.9" velocity="6.283"/>
  </joint>
  <!-- Knuckle (between the two intersecting base axes), ESTIMATE: cylinder r 0.015 along the flexion axis (y). -->
  <link name="ring_knuckle">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.015" length="0.030"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.015" length="0.030"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="3e-6" ixy="0" ixz="0" iyy="3e-6" iyz="0" izz="3e-6"/>
    </inertial>
  </link>

  <!-- j2 proximal flexion about -y through the same point. Limits: proposed -20/+86 deg; S1 alternative -55/+75 deg. -->
  <joint name="ring_proximal_flexion" type="revolute">
    <parent link="ring_knuckle"/>
    <child link="ring_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.349066" upper="1.500983" effort="2.9" velocity="6.283"/>
  </joint>
  <!-- Proximal link 0.075 m (measured). Box cross-section 0.036 x 0.036 m: ESTIMATE (S4 box about 37 x 34 mm). -->
  <link name="ring_proximal">
    <visual>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.075 0.036 0.036"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.075 0.036 0.036"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <mass value="0.18"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
  </link>

  <!-- j3 medial flexion about -y at +0.075 m (measured). Limits: proposed -10/+105 deg; S1 alternative -20/+105 deg. -->
  <joint name="ring_medial_flexion" type="revolute">
    <parent link="ring_proximal"/>
    <child link="ring_medial"/>
    <origin xyz="0.075 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.174533" upper="1.832596" effort="2.2" velocity="6.283"/>
  </joint>
  <!-- Medial link 0.040 m (measured). Box cross-section 0.031 x 0.031 m: ESTIMATE (S4 box about 31 x 31 mm). -->
  <link name="ring_medial">
    <visual>
      <origin xyz="0.020 0 0" rpy="0 0 0"/>
      <geometry><box size="0.040 0.031 0.031"/></geometry>
      <material name="finger_grey"/>
    </visual>
    <collision>
      <origin xyz="0.020 0 0" rpy="0 0 0"/>
      <geometry><box size="0.040 0.031 0.031"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="1.5e-5" iyz="0" izz="1.5e-5"/>
    </inertial>
  </link>

  <!-- j4 distal flexion about -y at a further +0.040 m, coupled 1:1 to j3 (S1, S3, S4). Same limits as j3. -->
  <joint name="ring_distal_flexion" type="revolute">
    <parent link="ring_medial"/>
    <child link="ring_distal"/>
    <origin xyz="0.040 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.174533" upper="1.832596" effort="2.2" velocity="6.283"/>
    <mimic joint="ring_medial_flexion" multiplier="1" offset="0"/>
  </joint>
  <!-- Distal link with hemispherical tip. Tip-sphere centre (0.029, 0, 0): public-model value (S4 reference point).
       Radius 0.014: ESTIMATE (S4 distal bounds 0..0.043 m with half-widths 12.5/14 mm; about 0.016 if S3's 4.5 cm
       is taken literally). Cylinder r 0.014 from the distal axis to the sphere centre + sphere r 0.014 (the
       Borst-style distal cylinder; S4 box half-width estimate 0.0135). Tip end at 0.043 m. -->
  <link name="ring_distal">
    <visual>
      <origin xyz="0.0145 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.014" length="0.029"/></geometry>
      <material name="tip_black"/>
    </visual>
    <visual>
      <origin xyz="0.029 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.014"/></geometry>
      <material name="tip_black"/>
    </visual>
    <collision>
      <origin xyz="0.0145 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.014" length="0.029"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.029 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.014"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.045"/>
      <inertia ixx="6e-6" ixy="0" ixz="0" iyy="6e-6" iyz="0" izz="6e-6"/>
    </inertial>
  </link>
</robot>
