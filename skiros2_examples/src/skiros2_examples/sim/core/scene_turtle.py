"""The world model's scene of a world file, as Turtle (``rosrun skiros2_examples world_to_scene <world.yaml>``).

The scene has what the robots know: the workstations (each with the ``skiros:ApproachPose`` where a robot parks),
the containers on them and the objects in the containers, with their poses in their parent's frame (the
frames of the world file), ``skiros:PerceptionFrameId`` naming the simulator's tf frame of each, and
``skiros:PublishTf``. Obstacles are left out: the robots do not know them. The robots themselves are instanciated
by their skill managers from ``owl/sim/sim_robots.ttl``.
"""

from skiros2_common.core import geometry as geo

from .models import MODELS

__all__ = ["CLASSES", "scene_from_world", "scene_ids"]

CLASSES = {"workstation": "skiros:Workstation", "approach": "skiros:ApproachPose", "tray": "skiros:Tray",
           "safe_tray": "skiros:SafeTray", "cube": "skiros:Cube"}
"""World-model classes of the world file's things."""

_HEADER = """# The world model's scene of {source}, written by world_to_scene (skiros2_examples.sim.core.scene_turtle):
# workstations with their approach poses, containers and objects, poses in the parent's frame.
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .

skiros:Scene-0 a owl:NamedIndividual, skiros:Scene ;
    rdfs:label "skiros:blank_scene" ;
    skiros:DiscreteReasoner "AauSpatialReasoner"^^xsd:string ;
    skiros:FrameId "map"^^xsd:string ;
{pose}    skiros:hasTemplate skiros:blank_scene ;
    skiros:contain {children} .
"""


def scene_ids(world):
    """{name: element id} of the scene's elements; approach poses are named ``<workstation>_approach``."""
    ids, n = {}, 1

    def add(name, cls):
        nonlocal n
        ids[name] = f"{cls}-{n}"
        n += 1

    for ws in world.workstations:
        add(ws.name, CLASSES["workstation"])
        add(ws.name + "_approach", CLASSES["approach"])
        for c in ws.containers:
            add(c.name, CLASSES["safe_tray" if c.safe else c.model])
            for o in c.objects:
                add(o.name, CLASSES[o.model])
    return ids


def _number(v):
    return f'"{v:.7f}"^^xsd:double'


def _pose(pose):
    (x, y, z), q = pose
    lines = [f"    skiros:Position{k} {_number(v)} ;" for k, v in zip("XYZ", (x, y, z), strict=True)]
    lines += [f"    skiros:Orientation{k} {_number(v)} ;" for k, v in zip("XYZW", q, strict=True)]
    return "\n".join(lines) + "\n"


def _element(eid, cls, label, parent_frame, pose, size=None, perception=None, children=()):
    text = [f"{eid} a owl:NamedIndividual, {cls} ;", f'    rdfs:label "{label}" ;',
            '    skiros:DiscreteReasoner "AauSpatialReasoner"^^xsd:string ;',
            f'    skiros:FrameId "{eid}"^^xsd:string ;', f'    skiros:BaseFrameId "{parent_frame}"^^xsd:string ;',
            '    skiros:PublishTf "true"^^xsd:boolean ;']
    if perception:
        text.append(f'    skiros:PerceptionFrameId "{perception}"^^xsd:string ;')
    if size:
        text += [f"    skiros:Size{k} {_number(v)} ;" for k, v in zip("XYZ", size, strict=True)]
    body = "\n".join(text) + "\n" + _pose(pose)
    if children:
        body += f"    skiros:contain {', '.join(children)} ;\n"
    return body.rstrip(" ;\n") + " .\n"


def scene_from_world(world):
    """The Turtle text of the world model's scene of ``world`` (a ``World``)."""
    ids = scene_ids(world)
    blocks = []
    for ws in world.workstations:
        wid = ids[ws.name]
        approach = geo.relative(ws.pose.pose(), ws.approach.pose())
        children = [ids[ws.name + "_approach"]] + [ids[c.name] for c in ws.containers]
        blocks.append(_element(wid, CLASSES["workstation"], ws.name, "map", ws.pose.pose(),
                               (MODELS[ws.model].size[0], MODELS[ws.model].size[1], 0.0), ws.name, children))
        blocks.append(_element(ids[ws.name + "_approach"], CLASSES["approach"], ws.name + "_approach", wid, approach))
        for c in ws.containers:
            blocks.append(_element(ids[c.name], CLASSES["safe_tray" if c.safe else c.model], c.name, wid,
                                   c.pose.pose(), MODELS[c.model].size, c.name, [ids[o.name] for o in c.objects]))
            for o in c.objects:
                blocks.append(_element(ids[o.name], CLASSES[o.model], o.name, ids[c.name], o.pose.pose(),
                                       MODELS[o.model].size, o.name))
    identity = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    head = _HEADER.format(source=world.source, pose=_pose(identity),
                          children=", ".join(ids[w.name] for w in world.workstations))
    return head + "\n" + "\n".join(blocks)
