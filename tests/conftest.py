"""Shared test fixtures."""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path

import pytest


class _Ref:
    """A task's handle (hashable, as Ray's ObjectRef: the sweep keys its pending tasks by it)."""

    def __init__(self, fn, spec):
        self.fn, self.spec = fn, spec


class FakeRay(types.ModuleType):
    """Stand-in for ray: a task runs in this process when its result is fetched.

    ``key`` names the task spec's field recorded in ``submitted`` (the sweep's job ``id``, tune's
    ``worker``); a task whose key is in ``crash`` fails on ``get`` as a lost Ray worker does."""

    def __init__(self, key: str, crash=()):
        super().__init__("ray")
        self.key, self.crash, self.options, self.submitted = key, set(crash), None, []

    def is_initialized(self):
        return True

    def cluster_resources(self):
        return {"CPU": 2.0}

    def remote(self, **options):
        self.options = options

        def wrap(fn):
            def submit(spec):
                self.submitted.append(spec[self.key])
                return _Ref(fn, spec)

            return types.SimpleNamespace(remote=submit)

        return wrap

    def wait(self, refs, num_returns=1, timeout=None):
        return refs[:num_returns], refs[num_returns:]

    def get(self, ref):
        if ref.spec[self.key] in self.crash:
            raise RuntimeError("WorkerCrashedError: the worker died unexpectedly")
        return ref.fn(ref.spec)


@pytest.fixture
def fake_ray(monkeypatch):
    """``fake_ray(key, crash=())`` installs a :class:`FakeRay` as the ``ray`` module and returns it."""

    def install(key: str, crash=()) -> FakeRay:
        fake = FakeRay(key, crash)
        monkeypatch.setitem(sys.modules, "ray", fake)
        return fake

    return install


@pytest.fixture
def load_tool():
    """``load_tool(name)``: the module ``tools/<name>.py`` (the tools are scripts, not a package)."""

    def load(name: str) -> types.ModuleType:
        path = Path(__file__).resolve().parents[1] / "tools" / f"{name}.py"
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module

    return load
