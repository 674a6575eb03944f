"""The ROS layer of the task manager: the ``/tm`` node (:mod:`.task_manager`) and its client
(:mod:`.task_manager_interface`)."""
