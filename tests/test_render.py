"""Rendering's shortcuts change no file: Jinja's bytecode cache of the compiled templates
(written, read back, corrupt, unwritable or refused) and CasADi's version read from its
dist-info instead of importlib.metadata."""
from __future__ import annotations

import importlib.util
import tempfile
from importlib import metadata
from pathlib import Path

import jinja2
import pytest
from talon_robotics.derive import pipeline
from talon_robotics.derive.codegen import render
from talon_robotics.derive.input.robot import load_robot

ROBOTS = Path(render.__file__).resolve().parents[1] / "input" / "robots"


@pytest.fixture(scope="module")
def paper_arm():
    """The paper arm's model and control modules, and their files rendered without a cache."""
    robot = load_robot(ROBOTS / "paper_arm.yaml")
    derived = pipeline.derive_all(robot)
    modules = [pipeline.model_module(robot, derived.programs, derived.base_parameters),
               pipeline.control_module(robot, derived)]
    plain = jinja2.Environment(loader=jinja2.FileSystemLoader(str(render.templates_dir())), **render._OPTIONS)
    render.environment.cache_clear()
    original = render.environment
    render.environment = lambda: plain
    try:
        files = [render.render_module(m, robot.source, robot.source_sha256) for m in modules]
    finally:
        render.environment = original
    return robot, modules, files


@pytest.fixture
def cache_folder(tmp_path, monkeypatch):
    """Jinja's default cache folder under tmp_path, and a fresh environment before and after."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    render.environment.cache_clear()
    yield tmp_path
    render.environment.cache_clear()


def _rendered(robot, modules):
    render.environment.cache_clear()     # a new process: only the bytecode cache is kept
    return [render.render_module(m, robot.source, robot.source_sha256) for m in modules]


def _entries(folder: Path) -> list[Path]:
    return sorted(folder.glob("_jinja2-cache-*/__talon_*.cache"))


def test_cache_written_then_read_gives_the_same_files(paper_arm, cache_folder, monkeypatch):
    robot, modules, files = paper_arm
    assert _rendered(robot, modules) == files
    entries = _entries(cache_folder)
    assert len(entries) == 3           # C header, C source, Python source
    calls = []
    real_compile = jinja2.Environment.compile
    monkeypatch.setattr(jinja2.Environment, "compile",
                        lambda self, *a, **k: calls.append(a) or real_compile(self, *a, **k))
    assert _rendered(robot, modules) == files
    assert calls == []                 # every template came from the cache


def test_corrupt_or_foreign_entries_are_compiled_again(paper_arm, cache_folder):
    robot, modules, files = paper_arm
    _rendered(robot, modules)
    entries = _entries(cache_folder)
    entries[0].write_bytes(b"j2 not a cache entry")
    entries[1].write_bytes(entries[1].read_bytes()[:40])      # cut short
    assert _rendered(robot, modules) == files


def test_entries_are_named_by_jinja_version_and_options(paper_arm, cache_folder, monkeypatch):
    robot, modules, _ = paper_arm
    _rendered(robot, modules)
    before = {p.name.split("_")[3] for p in _entries(cache_folder)}
    monkeypatch.setitem(render._OPTIONS, "trim_blocks", False)
    render.environment.cache_clear()
    render.environment().get_template("c/header.jinja")
    after = {p.name.split("_")[3] for p in _entries(cache_folder)}
    assert len(before) == 1 and len(after) == 2


def test_no_cache_where_it_cannot_be_made_or_written(paper_arm, cache_folder, monkeypatch):
    robot, modules, files = paper_arm

    def refused(self):
        raise RuntimeError("Cannot determine safe temp directory.")
    monkeypatch.setattr(jinja2.FileSystemBytecodeCache, "_get_default_cache_dir", refused)
    assert render._TemplateCache.in_default_folder() is None
    assert _rendered(robot, modules) == files
    monkeypatch.undo()
    monkeypatch.setattr(tempfile, "tempdir", str(cache_folder))

    def unwritable(*args, **kwargs):
        raise PermissionError(13, "Permission denied", kwargs.get("dir"))
    monkeypatch.setattr(tempfile, "NamedTemporaryFile", unwritable)
    assert _rendered(robot, modules) == files
    assert _entries(cache_folder) == []


def test_casadi_version_is_the_installed_one(monkeypatch):
    render.casadi_version.cache_clear()
    assert render.casadi_version() == metadata.version("casadi")
    render.casadi_version.cache_clear()
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)     # no dist-info found
    assert render.casadi_version() == metadata.version("casadi")
    render.casadi_version.cache_clear()
