<?xml version="1.0"?>
<robot name="kinds"><link name="base"><collision><origin xyz="0 0 0.01"/><geometry><box size="0.1 0.1 0.02"/></geometry></collision></link>
<link name="a"><collision><geometry><cylinder radius="0.01" length="0.05"/></geometry></collision></link>
<link name="b"><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
<link name="c"><collision><geometry><mesh filename="package://x/c.stl" scale="1e-3 1e-3 1e-3"/></geometry></collision></link>
<link name="tip"/>
<joint name="slide" type="prismatic"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="0" upper="0.02" effort="1" velocity="1"/></joint>
<joint name="spin" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/></joint>
<joint name="weld" type="fixed"><parent link="b"/><child link="c"/><origin xyz="0 0.01 0" rpy="1.5707963 0 0"/></joint>
<joint name="bend" type="revolute"><parent link="c"/><child link="tip"/><origin xyz="0 0 0.03"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="1.5" effort="1" velocity="1"/></joint>
</robot>
