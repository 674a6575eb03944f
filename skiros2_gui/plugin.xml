<library path="src">
  <class name="Skiros" type="skiros2_gui.gui.Skiros" base_class_type="rqt_gui_py::Plugin">
    <description>A general control GUI for SkiROS2: skills and tasks, the world model, logs.</description>
    <qtgui>
      <group>
        <label>SkiROS</label>
      </group>
      <label>SkiROS</label>
      <icon type="file">resource/icons/skiros.svg</icon>
      <statustip>A general control GUI for skiros</statustip>
    </qtgui>
  </class>
  <class name="SkirosSkills" type="skiros2_gui.plugins.SkillsPlugin" base_class_type="rqt_gui_py::Plugin">
    <description>SkiROS2 skills of every robot: parameters, Run, Tick once, Pause, Stop, live task trees.</description>
    <qtgui>
      <group>
        <label>SkiROS</label>
      </group>
      <label>SkiROS2 Skills</label>
      <icon type="file">resource/icons/skill.svg</icon>
      <statustip>Start and follow SkiROS2 skills</statustip>
    </qtgui>
  </class>
  <class name="SkirosWorldModel" type="skiros2_gui.plugins.WorldModelPlugin" base_class_type="rqt_gui_py::Plugin">
    <description>The SkiROS2 world model: scene tree, properties, relations, scene files.</description>
    <qtgui>
      <group>
        <label>SkiROS</label>
      </group>
      <label>SkiROS2 World Model</label>
      <icon type="file">resource/icons/scene.svg</icon>
      <statustip>View and edit the SkiROS2 world model</statustip>
    </qtgui>
  </class>
  <class name="SkirosLogs" type="skiros2_gui.plugins.LogsPlugin" base_class_type="rqt_gui_py::Plugin">
    <description>SkiROS2 progress log, saved task logs and their replay.</description>
    <qtgui>
      <group>
        <label>SkiROS</label>
      </group>
      <label>SkiROS2 Logs</label>
      <icon type="file">resource/icons/category.svg</icon>
      <statustip>SkiROS2 progress log and replay</statustip>
    </qtgui>
  </class>
</library>
