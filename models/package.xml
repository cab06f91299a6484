<?xml version="1.0"?>
<package format="2">
  <name>drake_biped</name>
  <version>0.1.0</version>
  <description>AMBER 3 models for drake-biped.</description>
  <maintainer email="drake-biped@example.com">drake-biped</maintainer>
  <license>BSD-3-Clause</license>
</package>
