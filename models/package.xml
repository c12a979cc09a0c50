<?xml version="1.0"?>
<package format="2">
  <name>drake_vs</name>
  <version>0.1.0</version>
  <description>Models shipped with drake_vs: resolved as package://drake_vs/...</description>
  <maintainer email="drake-vs@example.invalid">drake_vs developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
