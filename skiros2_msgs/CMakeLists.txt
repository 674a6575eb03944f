cmake_minimum_required(VERSION 3.0.2)
project(skiros2_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs actionlib_msgs)

add_message_files(FILES
  Condition.msg
  Param.msg
  Property.msg
  Relation.msg
  ResourceDescription.msg
  SkillProgress.msg
  Statement.msg
  TreeProgress.msg
  WmElement.msg
  WmMonitor.msg
)
add_service_files(FILES
  ResourceGetDescriptions.srv
  SkillCommand.srv
  WmGet.srv
  WmModify.srv
  WmQueryRelations.srv
  WmSetRelation.srv
  WoLoadAndSave.srv
  WoModify.srv
  WoQuery.srv
)
add_action_files(FILES AssignTask.action)

generate_messages(DEPENDENCIES std_msgs actionlib_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs actionlib_msgs)
