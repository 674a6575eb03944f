<?xml version="1.0"?>
<!-- The SkiROS2 GUI in its standalone host (rqt_gui -s gui.skiros where rqt is installed).

     Arguments:
       plugin    the plugin to open (as rqt_gui -s): Skiros (all tabs, default), skills, world, logs.
       settings  the settings file ("" = ~/.config/skiros2/skiros_gui.json). -->
<launch>
  <arg name="plugin" default="Skiros"/>
  <arg name="settings" default=""/>
  <node name="skiros_gui" pkg="skiros2_gui" type="skiros_gui" output="screen"
        args="$(eval '-s ' + arg('plugin') + ((' --settings ' + arg('settings')) if arg('settings') else ''))"/>
</launch>
