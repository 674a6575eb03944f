"""The generated messages are byte-identical to the original SkiROS2's: same md5 sums."""

import importlib
import subprocess

import pytest

ORIGINAL_MD5 = {
    "msg/Condition": "bb14a9ac922b0de986bc6c6a486485a0",
    "msg/Param": "eb04b7504512676dca105ab8842899a4",
    "msg/Property": "5b6c0ddf599766e37ee213fe87f04771",
    "msg/Relation": "6596e75cd61663ae5bcc18bf41e43915",
    "msg/ResourceDescription": "f305b743733527b01e745de4106cca51",
    "msg/SkillProgress": "14c02d9b9938298cf43e256d5d334a4c",
    "msg/Statement": "052db037d902fbb67131a3c41b93b371",
    "msg/TreeProgress": "82e5478691b0800a9d96112287389bb2",
    "msg/WmElement": "0fefbd22eac0424cfa1c8871ee3990af",
    "msg/WmMonitor": "ecc40ec88cb57baaf7cf8c07fd40a3c7",
    "srv/ResourceGetDescriptions": "689dba5a19baf7321e2b246602dfca10",
    "srv/SkillCommand": "1150e5b3a081e2e52deee5d82d9efb98",
    "srv/WmGet": "a03c7fe28a0cdf8073d54434e678721d",
    "srv/WmModify": "3777804bb09a7d142574f0ae4bc21501",
    "srv/WmQueryRelations": "5c95783a21284fc96a095a71049fa510",
    "srv/WmSetRelation": "77bf924d023af391d9b60bf1607be75e",
    "srv/WoLoadAndSave": "c662905d73fbee6703c2eda4c56b6502",
    "srv/WoModify": "dd76bb6e56a5980cc554cb4a6047bd97",
    "srv/WoQuery": "c279e11806ad32f0e36af84c5a02aba8",
    "msg/AssignTaskAction": "42510836f496e0f3418e54111ad6de48",
    "msg/AssignTaskGoal": "2e85394eee2ae974ce4d404b5bf05f46",
    "msg/AssignTaskResult": "618c38785819b45ec2970116048e0af3",
    "msg/AssignTaskFeedback": "618c38785819b45ec2970116048e0af3",
}


@pytest.mark.parametrize("name", sorted(ORIGINAL_MD5))
def test_generated_python_class_has_original_md5(name):
    kind, type_name = name.split("/")
    module = importlib.import_module(f"skiros2_msgs.{kind}")
    assert getattr(module, type_name)._md5sum == ORIGINAL_MD5[name]


def test_rosmsg_and_rossrv_report_original_md5():
    out = subprocess.run(["rosmsg", "md5", "skiros2_msgs/WmElement"], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ORIGINAL_MD5["msg/WmElement"]
    out = subprocess.run(["rossrv", "md5", "skiros2_msgs/WmGet"], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ORIGINAL_MD5["srv/WmGet"]


def test_message_constants_are_the_originals():
    from skiros2_msgs.msg import SkillProgress, WmMonitor
    from skiros2_msgs.srv import SkillCommandRequest, WmGetRequest, WmModifyRequest, WoLoadAndSaveRequest

    assert (SkillProgress.SUCCESS, SkillProgress.FAILURE, SkillProgress.RUNNING, SkillProgress.IDLE) == (1, 2, 3, 4)
    assert (WmMonitor.ADD, WmMonitor.UPDATE, WmMonitor.REMOVE, WmMonitor.RESET) == ("add", "update", "remove", "reset")
    assert (SkillCommandRequest.START, SkillCommandRequest.PAUSE, SkillCommandRequest.PREEMPT,
            SkillCommandRequest.TICK_ONCE) == ("start", "pause", "preempt", "tick_once")
    assert (WmGetRequest.GET, WmGetRequest.GET_TEMPLATE, WmGetRequest.RESOLVE,
            WmGetRequest.GET_RECURSIVE) == ("get", "get_template", "resolve", "get_recursive")
    assert WmModifyRequest.UPDATE_PROPERTIES == "update_properties"
    assert WmModifyRequest.REMOVE_RECURSIVE == "remove_recursive"
    assert (WoLoadAndSaveRequest.LOAD, WoLoadAndSaveRequest.SAVE) == ("load", "save")
