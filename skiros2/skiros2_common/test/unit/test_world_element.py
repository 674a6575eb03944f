"""Element: identity, properties, relations, reasoner data, matching, printing (reference §4.1)."""

import time

import pytest

from skiros2_common.core import world_element
from skiros2_common.core.discrete_reasoner import DiscreteReasoner
from skiros2_common.core.world_element import Element


# --- identity -------------------------------------------------------------------------------------
def test_defaults():
    e = Element()
    assert (e.type, e.label, e.id) == ("Unknown", "", "")
    assert e.isAbstract()
    assert list(e.available_properties) == [] and list(e.properties) == []
    assert e.getRelations() == []


def test_identity_setters():
    e = Element("skiros:Product", "cup")
    e.type = "skiros:Starter"
    e.label = "starter"
    e.id = "skiros:Starter-3"
    assert (e.type, e.label, e.id) == ("skiros:Starter", "starter", "skiros:Starter-3")
    assert not e.isAbstract()


@pytest.mark.parametrize("eid,number", [("skiros:Scene-0", 0), ("cora:Robot-1", 1), ("skiros:Starter-145", 145),
                                        ("", -1), ("skiros:Scene", -1), ("skiros:Scene-x", -1)])
def test_getIdNumber(eid, number):
    assert Element("t", "", eid).getIdNumber() == number


def test_setUri():
    e = Element("skiros:Product")
    e.setUri(12)
    assert e.id == "skiros:Product-12" and e.getIdNumber() == 12


def test_last_update_moves_on_changes():
    e = Element("skiros:Product")
    for change in (lambda: e.setProperty("k", 1), lambda: e.appendProperty("k", 2), lambda: e.removeProperty("k"),
                   lambda: e.addRelation("-1", "skiros:contain", "skiros:Box-1"),
                   lambda: e.removeRelation2("-1", "skiros:contain", "skiros:Box-1"), lambda: setattr(e, "label", "x")):
        t = time.time()
        time.sleep(0.001)
        change()
        assert e.getLastUpdate() > t


def test_last_update_sees_changes_through_held_properties():
    e = Element("skiros:Product")
    e.setProperty("skiros:Size", 1)
    t = time.time()
    time.sleep(0.001)
    e.getProperty("skiros:Size").setValue(2)
    assert e.getLastUpdate() > t


# --- properties -----------------------------------------------------------------------------------
def test_setProperty_infers_type_and_replaces_values():
    e = Element("t")
    e.setProperty("skiros:Size", 2.5)
    assert e.getProperty("skiros:Size").dataType() is float
    e.setProperty("skiros:Size", 3)          # int for float: converted
    assert e.getProperty("skiros:Size").values == [3.0]
    e.setProperty("skiros:Size", [1.0, 2.0])
    assert e.getProperty("skiros:Size").values == [1.0, 2.0]


def test_setProperty_keeps_multi_valued_dict_and_list_values():
    e = Element("t")
    e.setProperty("skiros:Tags", ["a", "b", "c"])
    e.setProperty("skiros:Info", {"k": [1, 2]})
    e.setProperty("skiros:Grid", [[1, 2], [3, 4]])
    assert e.getProperty("skiros:Tags").values == ["a", "b", "c"]
    assert e.getProperty("skiros:Info").values == [{"k": [1, 2]}]
    assert e.getProperty("skiros:Grid").values == [[1, 2], [3, 4]]
    assert e.getProperty("skiros:Grid").dataType() is list


@pytest.mark.parametrize("value,datatype,expected,pytype", [
    ("2", "xsd:int", [2], int), ("7", "xsd:integer", [7], int), (3, "xsd:int", [3], int),
    ("2.5", "xsd:double", [2.5], float), ("1", "xsd:float", [1.0], float),
    ("true", "xsd:boolean", [True], bool), ("false", "xsd:boolean", [False], bool),
    (5, "xsd:string", ["5"], str), (["1", "2"], "xsd:int", [1, 2], int),
])
def test_typed_setProperty_converts(value, datatype, expected, pytype):
    e = Element("t")
    e.setProperty("k", value, datatype)
    p = e.getProperty("k")
    assert p.values == expected and p.dataType() is pytype
    assert all(type(v) is pytype for v in p.values)


def test_typed_setProperty_replaces_an_existing_property_type():
    e = Element("t")
    e.setProperty("k", "abc")
    e.setProperty("k", "4", "xsd:int")
    assert e.getProperty("k").values == [4] and e.getProperty("k").dataType() is int


def test_typed_setProperty_bad_value_or_datatype_logged(errors, caplog):
    e = Element("t")
    e.setProperty("k", 1.5)
    e.setProperty("k", "abc", "xsd:int")       # the property is an int one now, left empty (as the original)
    assert e.getProperty("k").dataType() is int and e.getProperty("k").values == []
    assert len(errors()) == 1 and "abc" in errors()[0]
    e.setProperty("k", "1", "xsd:nonsense")    # warned; the type comes from the value
    assert e.getProperty("k").dataType() is str and e.getProperty("k").values == ["1"]
    assert any("xsd:nonsense" in r.getMessage() for r in caplog.records)


def test_setProperty_wrong_type_on_existing_logged_and_ignored(errors):
    e = Element("t")
    e.setProperty("skiros:Size", 1.0)
    e.setProperty("skiros:Size", "big")
    assert e.getProperty("skiros:Size").values == [1.0]
    assert len(errors()) == 1


def test_setProperty_force_convertion():
    e = Element("t")
    e.setProperty("skiros:Size", 1.0)
    e.setProperty("skiros:Size", ["2.5", 3], force_convertion=True)
    assert e.getProperty("skiros:Size").values == [2.5, 3.0]
    e.setProperty("skiros:Flag", True)
    e.setProperty("skiros:Flag", "false", force_convertion=True)
    assert e.getProperty("skiros:Flag").values == [False]


def test_setProperty_none_makes_or_clears_a_property():
    e = Element("t")
    e.setProperty("k", None)
    assert e.hasProperty("k") and not e.hasProperty("k", not_none=True)
    e.setProperty("n", 4)
    e.setProperty("n", None)
    assert e.getProperty("n").values == [] and e.getProperty("n").dataType() is int


def test_hasProperty_variants():
    e = Element("t")
    e.setProperty("skiros:Tags", ["a", "b"])
    e.setProperty("skiros:Empty", None)
    assert e.hasProperty("skiros:Tags")
    assert e.hasProperty("skiros:Tags", "b")
    assert not e.hasProperty("skiros:Tags", "z")
    assert e.hasProperty("skiros:Tags", not_none=True)
    assert e.hasProperty("skiros:Empty") and not e.hasProperty("skiros:Empty", not_none=True)
    assert not e.hasProperty("skiros:Missing")


def test_getProperty_missing_raises_keyerror():
    with pytest.raises(KeyError, match="skiros:Missing"):
        Element("t").getProperty("skiros:Missing")


def test_appendProperty_and_removeProperty():
    e = Element("t")
    e.appendProperty("k", "a")
    e.appendProperty("k", "b")
    assert e.getProperty("k").values == ["a", "b"]
    assert list(e.available_properties) == ["k"]
    assert [p.key for p in e.properties] == ["k"]
    e.removeProperty("k")
    e.removeProperty("k")  # absent: no error
    assert not e.hasProperty("k")


def test_appendProperty_wrong_type_logged(errors):
    e = Element("t")
    e.appendProperty("k", 1)
    e.appendProperty("k", "x")
    assert e.getProperty("k").values == [1]
    assert len(errors()) == 1


# --- relations ------------------------------------------------------------------------------------
def rel_tuples(rels):
    return [(r["src"], r["type"], r["dst"], r["state"], r["abstract"]) for r in rels]


def test_addRelation_without_duplicates():
    e = Element("skiros:Location", "", "skiros:Location-1")
    e.addRelation("-1", "skiros:contain", "skiros:Product-2")
    e.addRelation("-1", "skiros:contain", "skiros:Product-2")
    e.addRelation("-1", "skiros:contain", "skiros:Product-2", False)
    e.addRelation("Gripper", "skiros:hasA", "-1", True, True)
    assert rel_tuples(e.getRelations()) == [
        ("-1", "skiros:contain", "skiros:Product-2", True, False),
        ("-1", "skiros:contain", "skiros:Product-2", False, False),
        ("Gripper", "skiros:hasA", "-1", True, True)]


def test_addRelation_with_elements():
    owner = Element("skiros:Location")
    child = Element("skiros:Product")
    placed = Element("skiros:Product", "", "skiros:Product-5")
    owner.addRelation("-1", "skiros:contain", child)
    owner.addRelation("-1", "skiros:contain", child)
    owner.addRelation("-1", "skiros:contain", placed)
    assert rel_tuples(owner.getRelations()) == [("-1", "skiros:contain", "skiros:Product-5", True, False)]
    assert len(owner._local_relations) == 1 and owner._local_relations[0]["dst"] is child


def test_getRelations_filters():
    e = Element("t", "", "t-1")
    e.addRelation("-1", "skiros:contain", "a-1")
    e.addRelation("-1", "skiros:hasA", "b-1")
    e.addRelation("c-1", "skiros:contain", "-1")
    assert len(e.getRelations()) == 3
    assert len(e.getRelations(pred="skiros:contain")) == 2
    assert len(e.getRelations(pred=["skiros:contain", "skiros:hasA"])) == 3
    assert len(e.getRelations(pred=[])) == 3
    assert rel_tuples(e.getRelations(subj="-1", pred="skiros:contain"))[0][2] == "a-1"
    assert e.getRelations(obj="-1")[0]["src"] == "c-1"
    assert e.getRelations(subj="zz") == []
    assert e.getRelation(pred="skiros:hasA")["dst"] == "b-1"
    assert e.getRelation(pred="skiros:nothing") is None


def test_setRelation_replaces_same_predicate_on_self_side():
    e = Element("t", "", "t-1")
    e.addRelation("-1", "skiros:contain", "a-1")
    e.addRelation("-1", "skiros:contain", "b-1")
    e.addRelation("-1", "skiros:hasA", "c-1")
    e.addRelation("x-1", "skiros:contain", "-1")
    e.setRelation("-1", "skiros:contain", "d-1")
    assert sorted((r["src"], r["type"], r["dst"]) for r in e.getRelations()) == [
        ("-1", "skiros:contain", "d-1"), ("-1", "skiros:hasA", "c-1"), ("x-1", "skiros:contain", "-1")]
    e.setRelation("y-1", "skiros:contain", "-1")
    assert e.getRelations(obj="-1")[0]["src"] == "y-1"
    assert len(e.getRelations(obj="-1")) == 1


def test_hasRelation_self_and_own_id_are_interchangeable():
    e = Element("t", "", "t-1")
    e.addRelation("-1", "skiros:contain", "a-1")
    e.addRelation("b-1", "skiros:contain", "-1", False)
    assert e.hasRelation("-1", "skiros:contain", "a-1")
    assert e.hasRelation("t-1", "skiros:contain", "a-1")
    assert e.hasRelation("b-1", "skiros:contain", "t-1", False)
    assert not e.hasRelation("b-1", "skiros:contain", "t-1")   # state differs
    assert not e.hasRelation("-1", "skiros:contain", "a-1", True, True)
    assert not e.hasRelation("-1", "skiros:hasA", "a-1")


def test_removeRelation_variants():
    e = Element("t", "", "t-1")
    e.addRelation("-1", "skiros:contain", "a-1")
    e.addRelation("-1", "skiros:contain", "b-1")
    e.addRelation("-1", "skiros:hasA", "c-1")
    e.removeRelation({"src": "-1", "type": "skiros:contain", "dst": "a-1"})
    assert not e.hasRelation("-1", "skiros:contain", "a-1")
    e.removeRelation2("-1", "skiros:contain", "b-1", False)   # state differs: stays
    assert e.hasRelation("-1", "skiros:contain", "b-1")
    e.removeRelation2("-1", "skiros:contain", "b-1")
    assert not e.hasRelation("-1", "skiros:contain", "b-1")
    e.removeRelations(e.getRelations())
    assert e.getRelations() == []


# --- reasoner data --------------------------------------------------------------------------------
class FakeReasoner(DiscreteReasoner):
    """Owns skiros:Pos as ':Position' data; adds it when attached, removes it when detached."""

    def onAddProperties(self, element):
        element.setProperty("skiros:Pos", [0.0, 0.0])

    def onRemoveProperties(self, element):
        element.removeProperty("skiros:Pos")

    def hasData(self, element, get_code):
        return element.hasProperty("skiros:Pos", not_none=True)

    def getData(self, element, get_code):
        return list(element.getProperty("skiros:Pos").values)

    def setData(self, element, data, set_code):
        element.setProperty("skiros:Pos", list(data))

    def getAssociatedData(self):
        return [":Position"]

    def getAssociatedRelations(self):
        return ["skiros:near"]

    def getAssociatedProperties(self):
        return ["skiros:Pos"]


class OtherReasoner(FakeReasoner):
    def onAddProperties(self, element):
        element.setProperty("skiros:Other", 1)

    def onRemoveProperties(self, element):
        element.removeProperty("skiros:Other")

    def getAssociatedData(self):
        return [":Other"]

    def getAssociatedRelations(self):
        return []

    def getAssociatedProperties(self):
        return ["skiros:Other"]


@pytest.fixture
def reasoner():
    reg = world_element.reasoners
    saved = (reg.loaded, dict(reg.by_name), dict(reg.by_data_code), dict(reg.by_relation), dict(reg.by_property))
    reg.loaded = True
    r = FakeReasoner()
    reg.register(r)
    reg.register(OtherReasoner())
    yield r
    reg.loaded, reg.by_name, reg.by_data_code, reg.by_relation, reg.by_property = saved


def test_setProperty_discrete_reasoner_attaches_and_detaches(reasoner):
    e = Element("t")
    e.setProperty("skiros:DiscreteReasoner", "FakeReasoner")
    assert e.getProperty("skiros:Pos").values == [0.0, 0.0]
    e.setProperty("skiros:DiscreteReasoner", "OtherReasoner")
    assert not e.hasProperty("skiros:Pos")
    assert e.getProperty("skiros:Other").values == [1]


def test_setProperty_discrete_reasoner_again_keeps_data(reasoner):
    e = Element("t")
    e.setProperty("skiros:DiscreteReasoner", "FakeReasoner")
    e.setData(":Position", [1.0, 2.0])
    e.setProperty("skiros:DiscreteReasoner", ["FakeReasoner"])
    assert e.getData(":Position") == [1.0, 2.0]


def test_setData_attaches_reasoner_and_getData(reasoner):
    e = Element("t")
    e.setData(":Position", [1.0, 2.0])
    assert e.getProperty("skiros:DiscreteReasoner").values == ["FakeReasoner"]
    assert e.hasData(":Position")
    assert e.getData(":Position") == [1.0, 2.0]
    e.setData(":Position", [3.0, 4.0])
    assert e.getProperty("skiros:DiscreteReasoner").values == ["FakeReasoner"]


def test_setReasoner_unsetReasoner(reasoner):
    e = Element("t")
    e.setReasoner("FakeReasoner")
    e.setReasoner("FakeReasoner")
    assert e.getProperty("skiros:DiscreteReasoner").values == ["FakeReasoner"]
    assert e.hasProperty("skiros:Pos")
    e.unsetReasoner("FakeReasoner")
    assert not e.hasProperty("skiros:DiscreteReasoner", "FakeReasoner")
    assert not e.hasProperty("skiros:Pos")


def test_getAssociatedReasonerId(reasoner):
    e = Element("t")
    assert e.getAssociatedReasonerId(":Position") == "FakeReasoner"
    assert e.getAssociatedReasonerId("skiros:near") == "FakeReasoner"
    assert e.getAssociatedReasonerId("skiros:Pos") == "FakeReasoner"
    assert e.getAssociatedReasonerId("skiros:unknown") == ""


def test_unknown_data_code_raises(reasoner):
    with pytest.raises(KeyError, match=":Nothing"):
        Element("t").getData(":Nothing")


def test_unknown_reasoner_name_warns_and_keeps_the_tag(reasoner, caplog):
    e = Element("t")
    e.setProperty("skiros:DiscreteReasoner", "NoSuchReasoner")
    assert e.getProperty("skiros:DiscreteReasoner").values == ["NoSuchReasoner"]
    assert any("NoSuchReasoner" in r.getMessage() for r in caplog.records)


# --- matching -------------------------------------------------------------------------------------
def test_isInstance(fake_wmi):
    wmi = fake_wmi(relations=[("skiros:Starter-1", "skiros:contain", "skiros:Part-2")],
                   sub_classes={"skiros:Product": ["skiros:Starter"]})
    e = Element("skiros:Starter", "starter", "skiros:Starter-1")
    e.setProperty("skiros:Color", ["red", "blue"])
    assert e.isInstance(Element("skiros:Product"), wmi)
    assert e.isInstance(Element("skiros:Starter", "Unknown"), wmi)
    assert not e.isInstance(Element("skiros:Location"), wmi)
    assert not e.isInstance(Element("skiros:Product", "other"), wmi)
    t = Element("skiros:Product")
    t.setProperty("skiros:Color", "blue")
    assert e.isInstance(t, wmi)
    t.setProperty("skiros:Color", "green")
    assert not e.isInstance(t, wmi)
    has = Element("skiros:Product")
    has.setProperty("skiros:Color", "")     # "key must exist" filter
    assert e.isInstance(has, wmi)
    has.setProperty("skiros:Weight", "")
    assert not e.isInstance(has, wmi)
    r = Element("skiros:Product")
    r.addRelation("-1", "skiros:contain", "skiros:Part-2")
    assert e.isInstance(r, wmi)
    r.addRelation("-1", "skiros:contain", "skiros:Part-3")
    assert not e.isInstance(r, wmi)
    placeholder = Element("skiros:Product")
    placeholder.addRelation("-1", "skiros:contain", "Container")   # a param key: not checked here
    assert e.isInstance(placeholder, wmi)


# --- printing -------------------------------------------------------------------------------------
def test_printState():
    e = Element("skiros:Product", "cup")
    assert e.printState() == "skiros:Product-cup"
    e.id = "skiros:Product-3"
    assert repr(e) == "skiros:Product-3-cup"
    e.setProperty("skiros:Size", 2)
    e.addRelation("-1", "skiros:contain", "skiros:Part-1")
    e.setProperty("skiros:Color", "red")
    relation = "{'src': '-1', 'type': 'skiros:contain', 'dst': 'skiros:Part-1', 'state': True, 'abstract': False}"
    assert e.printState(verbose=True) == f"skiros:Product-3-cup\nskiros:Size:[2]\nskiros:Color:['red']\n{relation}"
    assert e.printState(verbose=True, filter="skiros:Color") == f"skiros:Product-3-cup\nskiros:Color:['red']\n{relation}"
    assert e.printState(verbose=True, filter="Color") == f"skiros:Product-3-cup\n{relation}"   # a key, not a part


# --- DiscreteReasoner base ------------------------------------------------------------------------
def test_discrete_reasoner_defaults():
    r = DiscreteReasoner()
    e = Element("t")
    assert r.parse(e, "add") is True
    assert r.getAssociatedData() == [] and r.getAssociatedRelations() == [] and r.getAssociatedProperties() == []
    assert r.computeRelations(e, e) == []
    for call in (lambda: r.hasData(e, ":X"), lambda: r.getData(e, ":X"), lambda: r.setData(e, 1, ":X")):
        with pytest.raises(NotImplementedError):
            call()


def test_discrete_reasoner_add_and_remove_properties():
    r = FakeReasoner()
    e = Element("t")
    r.addProperties(e)
    r.addProperties(e)
    assert e.getProperty("skiros:DiscreteReasoner").values == ["FakeReasoner"]
    assert e.getProperty("skiros:Pos").values == [0.0, 0.0]
    r.removeProperties(e)
    assert e.getProperty("skiros:DiscreteReasoner").values == []
    assert not e.hasProperty("skiros:Pos")


def test_discrete_reasoner_thread_runs_until_stopped():
    import threading

    class Looping(FakeReasoner):
        def __init__(self):
            super().__init__()
            self.running = threading.Event()

        def run(self):
            self.running.set()
            while not self.stopRequested:
                time.sleep(0.001)

    r = Looping()
    r.init("wmi")
    assert r._wmi == "wmi"
    r.execute()
    assert r.running.wait(5.0)
    thread = r._thread
    assert not r.stopRequested
    r.stop(timeout=5.0)
    assert r.stopRequested and not thread.is_alive()


# --- ontology name helpers (core.utils) -----------------------------------------------------------
def test_name_helpers():
    from skiros2_common.core import utils
    assert utils.split_lightstring("cora:Robot") == ("cora", "Robot")
    assert utils.split_lightstring(":Robot") == ("skiros", "Robot")
    assert utils.split_lightstring("Robot") == ("skiros", "Robot")
    assert utils.with_prefix("Wait") == "skiros:Wait" and utils.with_prefix(":Wait") == "skiros:Wait"
    assert utils.with_prefix("x:Y") == "x:Y"
    assert utils.camelize("skiros2_std_skills") == "Skiros2StdSkills"
    assert utils.camelize("utility_primitives") == "UtilityPrimitives"
    assert utils.as_list(None) == [] and utils.as_list([1]) == [1] and utils.as_list(1) == [1]
