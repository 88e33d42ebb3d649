<?xml version="1.0"?>
<package format="2">
  <name>drake_a1</name>
  <version>0.1.0</version>
  <description>Unitree A1 model written for drake-a1 from the published parameters.</description>
  <maintainer email="drake-a1@example.invalid">drake-a1 developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
