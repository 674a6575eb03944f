"""The World Model tab against a real world model server: the tree shows the scene and follows other clients'
changes; the dialogs and tables change the world model, values exactly as typed; scene files save and load;
selecting an element highlights its marker; nothing selected is an explained no-op."""

import pytest

from skiros2_common.core.world_element import Element


@pytest.fixture(scope="module")
def scene(wmi, spatial_reasoner):
    """Two boxes (one in the other), a product with typed properties."""
    outer = Element("skiros:LargeBox", "outer_box")
    outer.setData(":Position", [1.0, 0.5, 0.0])          # the spatial reasoner's properties (and a marker)
    outer.setData(":Orientation", [0.0, 0.0, 0.0, 1.0])
    outer.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    wmi.add_element(outer)
    inner = Element("skiros:Product", "inner_thing")
    inner.setProperty("skiros:Weight", 0.30000000000000004)
    inner.setProperty("skiros:CadModel", "a, b")
    inner.addRelation(outer.id, "skiros:contain", "-1")
    wmi.add_element(inner)
    unlabeled = Element("skiros:Product", "")
    unlabeled.setProperty("skiros:Weight", 2.0)
    unlabeled.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    wmi.add_element(unlabeled)
    return {"outer": outer.id, "inner": inner.id, "unlabeled": unlabeled.id}


@pytest.fixture
def view(make_view, gui, qtbot, scene):
    from skiros2_gui.widgets.world_model_view import WorldModelView

    v = make_view(WorldModelView)
    gui.wait_until(qtbot, lambda: all(v.tree.item(i) is not None for i in scene.values()), 30,
                   "the scene did not appear")
    return v


def row_value(table, key):
    return table.item(table.key_row(key), 1)


def test_the_tree_shows_the_scene_under_the_right_parents(view, wmi, scene):
    elements, _ = wmi.get_scene()
    assert {e.id for e in elements} == set(view.tree.ids())
    inner = view.tree.item(scene["inner"])
    assert inner.parent() is view.tree.item(scene["outer"])
    assert view.tree.item(scene["outer"]).parent() is view.tree.item("skiros:Scene-0")
    assert inner.text(0) == "inner_thing" and inner.text(1) == "skiros:Product"
    assert view.banner.isHidden()


def test_a_change_made_by_another_client_appears(view, wmi, gui, qtbot, scene):
    e = Element("skiros:Product", "from_elsewhere")
    e.addRelation(scene["outer"], "skiros:contain", "-1")
    wmi.add_element(e)
    gui.wait_until(qtbot, lambda: view.tree.item(e.id) is not None)
    assert view.tree.item(e.id).parent() is view.tree.item(scene["outer"])
    e.label = "renamed_elsewhere"
    wmi.update_element_properties(e)
    gui.wait_until(qtbot, lambda: view.tree.item(e.id).text(0) == "renamed_elsewhere")
    wmi.set_relation(scene["outer"], "skiros:contain", e.id, False)     # moved: now under the scene
    wmi.set_relation("skiros:Scene-0", "skiros:contain", e.id, True)
    gui.wait_until(qtbot, lambda: view.tree.item(e.id).parent() is view.tree.item("skiros:Scene-0"))
    wmi.remove_element(e.id)
    gui.wait_until(qtbot, lambda: view.tree.item(e.id) is None)


def class_path(wmi, cls, root="sumo:Object"):
    path = [cls]
    while path[-1] != root:
        parent = wmi.get_super_class(path[-1])
        assert parent is not None, f"{path[-1]} has no super class on the way to {root}"
        path.append(parent)
    return list(reversed(path[:-1]))


def drive_type_cascade(dialog, path, gui, qtbot):
    for level, cls in enumerate(path):
        gui.wait_until(qtbot, lambda level=level, cls=cls: dialog.select_type(level, cls), 15,
                       f"{cls} not offered at level {level}: {dialog.type_options(level)}")
    assert dialog.chosen_type == path[-1]


def test_adding_a_new_element_through_the_dialog_adds_it_to_the_world_model(view, wmi, gui, qtbot, scene):
    view.tree.select(scene["outer"])
    view.add_button.click()
    dialog = view.dialog
    drive_type_cascade(dialog, class_path(wmi, "skiros:Product"), gui, qtbot)
    dialog.label.setText("added_by_gui")
    dialog.accept()
    found = gui.wait_until(qtbot, lambda: wmi.resolve_elements(Element("skiros:Product", "added_by_gui")))
    assert found[0].hasRelation(scene["outer"], "skiros:contain", "-1")
    gui.wait_until(qtbot, lambda: view.tree.selected_id() == found[0].id, 10, "the new element is not selected")
    assert view.tree.item(found[0].id).parent() is view.tree.item(scene["outer"])


def test_adding_a_template_instanciates_it_with_its_parts(view, wmi, gui, qtbot, scene):
    view.tree.select("skiros:Scene-0")
    view.add_button.click()
    dialog = view.dialog
    drive_type_cascade(dialog, class_path(wmi, "rparts:ArmDevice"), gui, qtbot)
    gui.wait_until(qtbot, lambda: dialog.select_template("skiros:test_arm"), 15, f"templates: {dialog.templates()}")
    dialog.accept()
    arm = gui.wait_until(qtbot, lambda: [e for e in wmi.resolve_elements(Element("rparts:ArmDevice", "skiros:test_arm"))
                                         if e.hasRelation("skiros:Scene-0", "skiros:contain", "-1")])[0]
    parts = [r["dst"] for r in arm.getRelations(subj="-1", pred="skiros:hasA")]
    assert len(parts) == 2                                   # the template's gripper and camera came along
    gui.wait_until(qtbot, lambda: all(view.tree.item(p) is not None and view.tree.item(p).parent() is
                                      view.tree.item(arm.id) for p in parts))
    wmi.remove_element(arm.id)


def edit_cell(view, key, text):
    item = row_value(view.properties, key)
    assert item is not None, f"no row {key}"
    item.setText(text)


def test_editing_a_float_updates_it_exactly(view, wmi, gui, qtbot, scene):
    # the original cut floats to 4 decimals
    view.tree.select(scene["inner"])
    assert row_value(view.properties, "skiros:Weight").text() == "0.30000000000000004"
    edit_cell(view, "skiros:Weight", "0.123456789012345678")
    gui.wait_until(qtbot, lambda: wmi.get_element(scene["inner"]).getProperty("skiros:Weight").value
                   == 0.123456789012345678)
    gui.wait_until(qtbot, lambda: row_value(view.properties, "skiros:Weight").text() == repr(0.123456789012345678))


def test_property_text_with_a_comma_stays_one_value(view, wmi, gui, qtbot, scene):
    # the original split it into a list
    view.tree.select(scene["inner"])
    assert row_value(view.properties, "skiros:CadModel").text() == "a, b"
    edit_cell(view, "skiros:CadModel", "meshes/box.stl, scaled 1,5")
    gui.wait_until(qtbot, lambda: wmi.get_element(scene["inner"]).getProperty("skiros:CadModel").values
                   == ["meshes/box.stl, scaled 1,5"])


def test_an_empty_label_stays_empty(view, wmi, gui, qtbot, scene):
    # the original showed and wrote back "None"
    view.tree.select(scene["unlabeled"])
    assert row_value(view.properties, "label").text() == ""
    assert view.tree.item(scene["unlabeled"]).text(0) == scene["unlabeled"]     # the id stands in for it
    edit_cell(view, "skiros:Weight", "2.5")
    gui.wait_until(qtbot, lambda: wmi.get_element(scene["unlabeled"]).getProperty("skiros:Weight").value == 2.5)
    assert wmi.get_element(scene["unlabeled"]).label == ""
    assert row_value(view.properties, "label").text() == ""


def test_a_value_that_does_not_read_as_the_type_is_refused_and_said(view, wmi, gui, qtbot, scene):
    view.tree.select(scene["inner"])
    before = wmi.get_element(scene["inner"]).getProperty("skiros:Weight").value
    edit_cell(view, "skiros:Weight", "heavy")
    assert "not a number" in view.messages.text()
    assert row_value(view.properties, "skiros:Weight").text() == repr(before)
    assert wmi.get_element(scene["inner"]).getProperty("skiros:Weight").value == before


def test_add_and_remove_property_and_relation(view, wmi, gui, qtbot, scene):
    view.tree.select(scene["outer"])
    view.add_property_button.click()
    dialog = view.dialog
    dialog.key.setEditText("skiros:ContainerState")
    dialog.type.setCurrentText("str")
    dialog.value.setText("Empty, almost")
    dialog._accept()
    gui.wait_until(qtbot, lambda: wmi.get_element(scene["outer"]).hasProperty("skiros:ContainerState",
                                                                                "Empty, almost"))
    gui.wait_until(qtbot, lambda: view.properties.key_row("skiros:ContainerState") >= 0)
    view.properties.selectRow(view.properties.key_row("skiros:ContainerState"))
    view.remove_property_button.click()
    gui.wait_until(qtbot, lambda: not wmi.get_element(scene["outer"]).hasProperty("skiros:ContainerState"))

    view.add_relation_button.click()
    dialog = view.dialog
    dialog.object.setCurrentIndex(dialog.object.findData(scene["unlabeled"]))
    dialog.predicate.setEditText("skiros:partReference")
    dialog._accept()
    gui.wait_until(qtbot, lambda: (scene["outer"], "skiros:partReference", scene["unlabeled"])
                   in view.relations.relations(), 15, lambda: f"{view.messages.history[-3:]} {[(h.what, h.state) for h in view.backend.runner.pending()]}")
    row = view.relations.relations().index((scene["outer"], "skiros:partReference", scene["unlabeled"]))
    view.relations.selectRow(row)
    view.remove_relation_button.click()
    gui.wait_until(qtbot, lambda: not wmi.get_element(scene["outer"]).hasRelation(
        "-1", "skiros:partReference", scene["unlabeled"]))


def test_what_a_reasoner_manages_cannot_be_removed(view, wmi, gui, qtbot, scene):
    view.tree.select(scene["outer"])
    gui.wait_until(qtbot, lambda: view.properties.key_row("skiros:PositionX") >= 0)
    gui.wait_until(qtbot, lambda: "skiros:PositionX" in view._protected(view.selected()), 10,
                   "the spatial reasoner's properties are not known")
    view.properties.selectRow(view.properties.key_row("skiros:PositionX"))
    view.remove_property_button.click()
    assert "managed by a reasoner" in view.messages.text()
    assert wmi.get_element(scene["outer"]).hasProperty("skiros:PositionX")


def test_save_and_load_a_scene(view, wmi, gui, qtbot, scene, workspace):
    import os

    view.scene_file.setText("gui_saved.turtle")
    view.save_button.click()
    gui.wait_until(qtbot, lambda: os.path.exists(os.path.join(workspace, "gui_saved.turtle")))
    gui.wait_until(qtbot, lambda: "Saved the scene" in view.messages.text())
    extra = Element("skiros:Product", "not_in_the_file")
    extra.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    wmi.add_element(extra)
    gui.wait_until(qtbot, lambda: view.tree.item(extra.id) is not None)
    view.load_button.click()
    view.dialog.accept()                                    # "Replace the scene with gui_saved.turtle?"
    gui.wait_until(qtbot, lambda: view.tree.item(extra.id) is None, 30, "the loaded scene is not shown")
    assert view.tree.item(scene["inner"]) is not None
    assert wmi.get_element(scene["inner"]).label == "inner_thing"


def test_nothing_selected_buttons_explain_instead_of_crashing(view, qtbot):
    # the original raised when nothing was selected
    view.tree.clearSelection()
    for button in (view.add_button, view.remove_button, view.add_property_button, view.remove_property_button,
                   view.add_relation_button, view.remove_relation_button):
        assert not button.isEnabled()
    for action in (view.add_element, view.remove_element, view.add_property, view.remove_property,
                   view.add_relation, view.remove_relation):
        action()
        assert "Select an element first" in view.messages.text()
    view.scene_file.setText("")
    view.load_scene()
    assert "Give the scene file" in view.messages.text()


def test_selecting_an_element_highlights_its_marker_in_rviz(view, gui, qtbot, scene, ros_node):
    import rospy
    from std_msgs.msg import String

    seen = []
    sub = rospy.Subscriber("/wm_markers/highlight", String, lambda m: seen.append(m.data))
    try:
        gui.wait_until(qtbot, lambda: sub.get_num_connections() > 0)
        view.tree.select(scene["inner"])
        gui.wait_until(qtbot, lambda: seen and seen[-1] == scene["inner"])
        view.tree.clearSelection()
        gui.wait_until(qtbot, lambda: seen[-1] == "")
    finally:
        sub.unregister()


def test_filter_shows_matches_with_their_parents(view, qtbot, scene):
    view.filter.setText("inner_thing")
    assert not view.tree.item(scene["inner"]).isHidden()
    assert not view.tree.item(scene["outer"]).isHidden()
    assert view.tree.item(scene["unlabeled"]).isHidden()
    view.filter.setText("")
    assert not view.tree.item(scene["unlabeled"]).isHidden()


def test_settings_round_trip(view, make_view, tmp_path, qtbot):
    from skiros2_gui.core.settings import JsonSettingsStore
    from skiros2_gui.widgets.world_model_view import WorldModelView

    store = JsonSettingsStore(str(tmp_path / "s.json"))
    view.scene_file.setText("my_world.turtle")
    view.filter.setText("box")
    view.save_settings(store.root())
    store.save()
    again = make_view(WorldModelView)
    again.restore_settings(JsonSettingsStore(str(tmp_path / "s.json")).root())
    assert again.scene_file.text() == "my_world.turtle" and again.filter.text() == "box"
