"""The world model's command-line tools (``rosrun skiros2_world_model <tool> --help``).

Each tool is a thin layer over :class:`WorldModelInterface`; ``scripts/<tool>`` calls ``main_<tool>``.
Exit codes: 0 done, 1 the world model refused or failed the request, 2 bad command line,
3 no ROS master or no world model server (the message says what to start).
"""

import argparse
import json
import os
import sys
import textwrap

from skiros2_common.core.vocabulary import SCENE_ROOT

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_USAGE = 2
EXIT_NOT_CONNECTED = 3

_EPILOG = ("Exit codes: 0 done, 1 the world model refused the request, 2 bad arguments, "
           "3 no ROS master or no world model server. Talks to the services wm/... of the world model "
           "in the namespace ROS_NAMESPACE (default: /wm/...) on the master of ROS_MASTER_URI.")


def _wrap(text):
    """Fills paragraphs to 100 columns, leaving indented lines (examples) as they are."""
    out = []
    for para in text.split("\n\n"):
        if para.startswith("  ") or "\n  " in para:
            out.append(para)
        else:
            out.append(textwrap.fill(para, 100))
    return "\n\n".join(out)


class _Failed(Exception):
    def __init__(self, message, code):
        super().__init__(message)
        self.code = code


def _parser(prog, description):
    p = argparse.ArgumentParser(prog=prog, description=_wrap(description), epilog=_wrap(_EPILOG),
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--timeout", type=float, default=3.0, metavar="S",
                   help="seconds to wait for the world model services (default 3)")
    return p


def _connect(prog, timeout):
    """A WorldModelInterface, or _Failed with a message saying what to start."""
    import rosgraph

    from skiros2_world_model.ros.ontology_interface import START_HINT, master_online
    from skiros2_world_model.ros.world_model_interface import WmException, WorldModelInterface

    if not master_online():
        raise _Failed(f"no ROS master at {rosgraph.get_master_uri()}: start `roscore` (or "
                      f"`roslaunch skiros2 skiros.launch`). {START_HINT}", EXIT_NOT_CONNECTED)
    try:
        return WorldModelInterface(prog, wait_timeout=timeout)
    except WmException as e:
        raise _Failed(str(e), EXIT_NOT_CONNECTED) from None


def _run(prog, body):
    """Runs ``body()``; prints expected errors as one line and returns the exit code."""
    from skiros2_world_model.ros.world_model_interface import WmException

    try:
        body()
        return EXIT_OK
    except _Failed as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return e.code
    except WmException as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return EXIT_OK


def _prog(default):
    return os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else default


# --- view_scene ----------------------------------------------------------------------------------
def format_scene(elements, children_preds, verbose=False, root=SCENE_ROOT):
    """The scene as text lines: a tree from ``root`` over ``children_preds``, then what it did not reach."""
    from skiros2_common.core.world_element import SELF

    by_id = {e.id: e for e in elements}
    children = {e.id: [] for e in elements}
    placed = set()
    for e in elements:
        for r in e.getRelations():
            src = e.id if r["src"] == SELF else r["src"]
            dst = e.id if r["dst"] == SELF else r["dst"]
            if src == e.id and r["type"] in children_preds and dst in by_id and dst != e.id:
                if (r["type"], dst) not in children[e.id]:
                    children[e.id].append((r["type"], dst))
    lines = []

    def describe(e):
        return f"{e.id} \"{e.label}\" ({e.type})"

    def details(e, indent, tree_children, parent_link=None):
        if not verbose:
            return
        for p in e.properties:
            values = ", ".join(json.dumps(v) if isinstance(v, (dict, list)) else str(v) for v in p.values)
            lines.append(f"{indent}  . {p.key} = {values}")
        for r in e.getRelations():
            src = e.id if r["src"] == SELF else r["src"]
            dst = e.id if r["dst"] == SELF else r["dst"]
            if src == e.id and (r["type"], dst) in tree_children or (src, r["type"]) == parent_link:
                continue
            lines.append(f"{indent}  ~ {src} {r['type']} {dst}")

    def walk(eid, pred, parent, depth):
        e = by_id[eid]
        indent = "  " * depth
        lines.append(f"{indent}{pred + ' -> ' if pred else ''}{describe(e)}")
        placed.add(eid)
        details(e, indent, children[eid], (parent, pred) if parent else None)
        for p, child in children[eid]:
            if child in placed:
                lines.append(f"{indent}  {p} -> {child} (shown above)")
            else:
                walk(child, p, eid, depth + 1)

    start = root if root in by_id else (elements[0].id if elements else None)
    if start is not None:
        walk(start, "", None, 0)
    rest = [e for e in elements if e.id not in placed]
    if rest:
        lines.append(f"({len(rest)} more scene elements, reached over other relations: use --all to place them)"
                     if not verbose else f"{len(rest)} more scene elements, reached over other relations:")
        if verbose:
            for e in rest:
                lines.append(f"  {describe(e)}")
                details(e, "  ", [])
    return lines


def main_view_scene(argv=None):
    prog = _prog("view_scene")
    p = _parser(prog, "Prints the scene of the world model as a tree: id, label and type of every element, "
                      "indented below its parent over spatial relations (skiros:spatiallyRelated and "
                      "sub-properties: contain, hasA, ...).")
    p.add_argument("-v", "--verbose", action="store_true", help="also print properties and other relations")
    p.add_argument("-a", "--all", action="store_true",
                   help="indent over every scene relation (skiros:sceneProperty: also skills, parameters)")
    p.add_argument("--root", default=SCENE_ROOT, help="print the branch of this element (default the scene)")
    args = p.parse_args(argv)

    def body():
        wmi = _connect(prog, args.timeout)
        preds = set(wmi.get_sub_properties("skiros:sceneProperty" if args.all else "skiros:spatiallyRelated"))
        if args.root == SCENE_ROOT:
            elements, snapshot = wmi.get_scene()
        else:
            elements, snapshot = wmi.get_branch(args.root), ""
        print("\n".join(format_scene(elements, preds, args.verbose, args.root)))
        if args.verbose and snapshot:
            print(f"(snapshot {snapshot}, {len(elements)} elements)")

    return _run(prog, body)


# --- simple_query --------------------------------------------------------------------------------
def main_simple_query(argv=None):
    prog = _prog("simple_query")
    p = _parser(prog, "Runs a SPARQL SELECT query on the world model and prints one line per result row "
                      "(terms separated by spaces).\n\nExample:\n  simple_query 'SELECT ?x WHERE "
                      "{ ?x rdfs:subClassOf skiros:Location . }'")
    p.add_argument("query", help="the SPARQL query ('-' reads it from standard input)")
    p.add_argument("--no-cut-prefix", action="store_true", help="print full IRIs (N3 form) instead of prefix:name")
    p.add_argument("--context", default="", help="graph to query (default: all)")
    args = p.parse_args(argv)

    def body():
        query = sys.stdin.read() if args.query == "-" else args.query
        wmi = _connect(prog, args.timeout)
        rows = wmi.query_ontology(query, cut_prefix=not args.no_cut_prefix, context=args.context)
        for row in rows:
            print(row)
        if not rows:
            print("(no rows)", file=sys.stderr)

    return _run(prog, body)


# --- load_scene / save_scene ---------------------------------------------------------------------
def _file_tool(action, argv):
    prog = _prog(f"{action}_scene")
    verb = {"load": "Loads a scene file (Turtle) into", "save": "Saves a context of the world model to"}[action]
    p = _parser(prog, f"{verb} the world model. FILE is relative to the server's ~workspace_dir "
                      "(default: the server's default file, scene.turtle).")
    p.add_argument("file", nargs="?", default="", help="the file, relative to the workspace of the server")
    p.add_argument("--context", default="scene", help="the context (default: scene)")
    args = p.parse_args(argv)

    def body():
        wmi = _connect(prog, args.timeout)
        ok = wmi.load(args.file, args.context) if action == "load" else wmi.save(args.file, args.context)
        if not ok:
            raise _Failed(f"the world model did not {action} '{args.file or '(default file)'}' "
                          f"(context {args.context}); see the server's log", EXIT_FAILED)
        done = "loaded" if action == "load" else "saved"
        print(f"{done} {args.file or '(default file)'} ({args.context})")

    return _run(prog, body)


def main_load_scene(argv=None):
    return _file_tool("load", argv)


def main_save_scene(argv=None):
    return _file_tool("save", argv)


# --- edit_scene ----------------------------------------------------------------------------------
def parse_value(text):
    """A property value from the command line: JSON numbers, true/false and lists; anything else is a string
    (write ``'"12"'`` for the string 12)."""
    try:
        value = json.loads(text)
    except ValueError:
        return text
    if isinstance(value, (bool, int, float, str, list, dict)):
        return value
    return text


def _properties(pairs):
    props = []
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise _Failed(f"property '{pair}' is not KEY=VALUE", EXIT_USAGE)
        props.append((key, parse_value(value)))
    return props


def main_edit_scene(argv=None):
    prog = _prog("edit_scene")
    p = _parser(prog, "Edits the scene of the world model.\n\nExamples:\n"
                      "  edit_scene add skiros:Product cup -p skiros:Weight=0.3 --parent skiros:Scene-0\n"
                      "  edit_scene instanciate skiros:test_robot --recursive\n"
                      "  edit_scene set skiros:Product-3 -p skiros:ContainerState='\"Empty\"'\n"
                      "  edit_scene relate skiros:LargeBox-4 skiros:contain skiros:Product-3\n"
                      "  edit_scene remove skiros:Product-3")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    prop_help = "a property KEY=VALUE (repeatable); VALUE is JSON (3, 0.5, true, [1,2]) or else a string"

    a = sub.add_parser("add", help="add an element of a type under a parent; prints its id")
    a.add_argument("type", help="the ontology class, e.g. skiros:Product")
    a.add_argument("label", nargs="?", default="", help="its label")
    a.add_argument("-p", "--property", action="append", metavar="KEY=VALUE", help=prop_help)
    a.add_argument("--parent", default=SCENE_ROOT, help="the parent element (default skiros:Scene-0)")
    a.add_argument("--relation", default="skiros:contain", help="relation parent -> element (default skiros:contain)")
    a.add_argument("--no-parent", action="store_true", help="add it without a parent relation")

    i = sub.add_parser("instanciate", help="add an instance of a template individual of the ontology; prints the ids")
    i.add_argument("template", help="the template individual, e.g. skiros:test_robot")
    i.add_argument("-r", "--recursive", action="store_true", help="also instanciate what it hasA / contains")
    i.add_argument("--parent", default=SCENE_ROOT, help="the parent element (default skiros:Scene-0)")
    i.add_argument("--relation", default="skiros:contain", help="relation parent -> element (default skiros:contain)")

    s = sub.add_parser("set", help="set properties (and the label) of an element")
    s.add_argument("id", help="the element id, e.g. skiros:Product-3")
    s.add_argument("-p", "--property", action="append", metavar="KEY=VALUE", help=prop_help)
    s.add_argument("--label", help="a new label")

    r = sub.add_parser("relate", help="add (or, with --remove, remove) a relation between two elements")
    r.add_argument("subject")
    r.add_argument("predicate")
    r.add_argument("object")
    r.add_argument("--remove", action="store_true", help="remove the relation instead")

    d = sub.add_parser("remove", help="remove an element (and what it spatially holds) by id")
    d.add_argument("id", help="the element id, e.g. skiros:Product-3")
    d.add_argument("--non-recursive", action="store_true", help="remove only this element")

    args = p.parse_args(argv)

    def body():
        from skiros2_world_model.ros.world_model_interface import Element

        props = _properties(getattr(args, "property", None))
        wmi = _connect(prog, args.timeout)
        if args.command == "add":
            e = Element(args.type, args.label)
            for key, value in props:
                e.setProperty(key, value)
            if not args.no_parent:
                e.addRelation(args.parent, args.relation, "-1")
            wmi.add_element(e)
            print(e.id)
        elif args.command == "instanciate":
            bound = set()
            root = wmi.instanciate(args.template, args.recursive,
                                   [{"src": args.parent, "type": args.relation, "dst": "-1"}], antiloop_bind=bound)
            for e in wmi.get_branch(root.id, "skiros:spatiallyRelated") if args.recursive else [root]:
                print(e.id)
        elif args.command == "set":
            e = wmi.get_element(args.id)
            for key, value in props:
                e.setProperty(key, value)
            if args.label is not None:
                e.label = args.label
            wmi.update_element_properties(e)
            print(e.id)
        elif args.command == "relate":
            ok = wmi.set_relation(args.subject, args.predicate, args.object, not args.remove)
            if not ok:
                raise _Failed("the world model did not change the relation", EXIT_FAILED)
            print(f"{'removed' if args.remove else 'added'} {args.subject} {args.predicate} {args.object}")
        elif args.command == "remove":
            wmi.remove_element(args.id, recursive=not args.non_recursive)
            print(f"removed {args.id}")

    return _run(prog, body)
