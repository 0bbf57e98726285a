<robot name="tiny"><link name="palm"/><link name="mid"/><link name="tip"/>
<joint name="j0" type="revolute"><parent link="palm"/><child link="mid"/><origin xyz="0 0 0.05" rpy="0 0.1 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1.5" effort="1" velocity="1"/></joint>
<joint name="j1" type="revolute"><parent link="mid"/><child link="tip"/><origin xyz="0 0 0.04"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5" effort="1" velocity="1"/><mimic joint="j0" multiplier="0.5" offset="0.1"/></joint>
</robot>
