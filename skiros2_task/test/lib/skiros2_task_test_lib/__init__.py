"""The task manager's integration-test skill library (loaded by skill managers as ``skiros2_task_test_lib``): parts
picked from and placed into containers by robots that stand at them (no driving), so that a plan's steps are tied
to the robots that can reach the containers, and a pick that fails once for "slippery" parts."""
