"""Skills by robot and ontology category; single-child levels merged; same-named skills of two robots stay apart."""

from skiros2_gui.core.skill_catalog import RecentSkills, catalog, skill_matches

PARENTS = {"skiros:Wait": "skiros:UtilityPrimitives", "skiros:UtilityPrimitives": "skiros:Skiros2StdSkills",
           "skiros:Skiros2StdSkills": "skiros:Skill", "skiros:Pick": "skiros:Manipulation",
           "skiros:Place": "skiros:Manipulation", "skiros:Manipulation": "skiros:MyLib",
           "skiros:Drive": "skiros:MyLib", "skiros:MyLib": "skiros:Skill"}


def test_categories_follow_the_class_chain_and_merge_single_children():
    entries = catalog({"/a": {"wait": "skiros:Wait", "pick": "skiros:Pick", "place": "skiros:Place",
                              "drive": "skiros:Drive"}}, PARENTS)
    paths = {e.label: e.path for e in entries}
    assert paths["wait"] == ("Skiros2StdSkills/UtilityPrimitives",)
    assert paths["pick"] == ("MyLib", "Manipulation") and paths["drive"] == ("MyLib",)


def test_same_skill_on_two_robots_is_two_entries():
    entries = catalog({"/a": {"wait": "skiros:Wait"}, "/b": {"wait": "skiros:Wait"}}, PARENTS)
    assert [e.key for e in entries] == [("/a", "wait"), ("/b", "wait")]
    assert skill_matches(entries[1], "wait b") and not skill_matches(entries[1], "pick")


def test_unknown_types_have_no_category():
    assert catalog({"/a": {"x": "skiros:Unknown"}}, {})[0].path == ()


def test_recent_skills_most_recent_first_without_duplicates():
    recent = RecentSkills([["/a", "wait"], "junk", ["/b", "pick"]], limit=3)
    recent.used("/b", "pick")
    recent.used("/c", "place")
    recent.used("/d", "drive")
    assert list(recent) == [("/d", "drive"), ("/c", "place"), ("/b", "pick")]
