"""Skill libraries written for the original SkiROS2, kept in the original's style (camelCase API, format
strings, star-like imports): the skill manager must load and run them unchanged (issue 4, "done when")."""
