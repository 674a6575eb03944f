#!/usr/bin/env python3
"""Benchmark of the ontology store (no ROS): loading, the class/property hierarchy, and hierarchy queries.

Measures, on the project's ontologies (skiros2/skiros2/owl): loading the files, computing the hierarchy with the
OWL 2 RL sub-class/sub-property rules, refreshing it after a skill class is added (what the skill manager does once
per skill), a full owlrl OWLRL_Semantics closure of the same TBox for comparison, and sub_classes / is_subclass
queries. Medians over --reps runs.

Usage (from the repository root, in the environment of skiros2/skiros2/scripts/setup.sh):
    python3 skiros2_world_model/bench/bench_ontology.py [--reps 5]
"""

import argparse
import os
import statistics
import time

from rdflib import RDFS

from skiros2_world_model.core import ontology as ontology_module
from skiros2_world_model.core.ontology import Ontology

OWL_DIR = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "skiros2", "skiros2",
                                        "owl"))


def timed(fn, reps):
    times = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--reps", type=int, default=5, help="runs per figure (median)")
    args = parser.parse_args(argv)

    def load(parse=True):
        if parse:
            ontology_module._PARSED.clear()  # a file loaded again in one process is not parsed again
        onto = Ontology()
        onto.load_directory(OWL_DIR)
        return onto

    load_s = timed(load, args.reps)
    load_again_s = timed(lambda: load(parse=False), args.reps)
    onto = load()
    hierarchy_s = timed(onto.refresh_hierarchy, args.reps)
    counter = iter(range(10**6))

    def add_skill_class():
        onto.add_triples([(f"skiros:BenchSkill{next(counter)}", RDFS.subClassOf, "skiros:Skill")], context="skills")
        onto.sub_classes("skiros:Skill")          # the hierarchy is refreshed lazily, on the next question

    add_s = timed(add_skill_class, args.reps)

    def closure():
        import owlrl
        from rdflib import Graph

        tbox = Graph()
        for triple in load().graph.triples((None, None, None)):
            tbox.add(triple)
        owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(tbox)

    closure_s = timed(closure, max(1, min(args.reps, 3)))
    n = 20000
    sub_us = timed(lambda: [onto.sub_classes("sumo:Entity") for _ in range(n)], 3) / n * 1e6
    is_us = timed(lambda: [onto.is_subclass("cora:Robot", "sumo:Agent") for _ in range(n)], 3) / n * 1e6
    print(f"Ontology store ({len(onto.graph)} triples in {OWL_DIR}), medians of {args.reps}:")
    print(f"| load the files | {load_s * 1e3:.1f} ms |")
    print(f"| load them again in the same process (parsed once: in-process world models of tests) | "
          f"{load_again_s * 1e3:.1f} ms |")
    print(f"| hierarchy (OWL 2 RL sub-class/sub-property rules) | {hierarchy_s * 1e3:.1f} ms |")
    print(f"| add a skill class + refreshed answer | {add_s * 1e3:.1f} ms |")
    print(f"| load + owlrl OWLRL_Semantics closure of the same TBox (for comparison) | {closure_s * 1e3:.0f} ms |")
    print(f"| sub_classes('sumo:Entity') | {sub_us:.1f} us |")
    print(f"| is_subclass('cora:Robot', 'sumo:Agent') | {is_us:.1f} us |")


if __name__ == "__main__":
    main()
