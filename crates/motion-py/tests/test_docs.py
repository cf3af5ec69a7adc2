"""The examples in the docstrings run and print what they say."""

import doctest
import pathlib

import rational_motion as rm

ROOT = pathlib.Path(__file__).resolve().parents[3]


def test_docstring_examples(monkeypatch):
    monkeypatch.chdir(ROOT)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    objects = [rm] + [getattr(rm, name) for name in rm.__all__]
    objects += [getattr(rm.Motion, name) for name in dir(rm.Motion) if not name.startswith("_")]
    seen = set()
    examples = 0
    for obj in objects:
        for test in finder.find(obj, name=getattr(obj, "__name__", "rm"), module=False, globs={"rm": rm}):
            if test.name in seen or not test.examples:
                continue
            seen.add(test.name)
            examples += len(test.examples)
            runner.run(test)
    failed, _ = runner.summarize(verbose=False)
    assert failed == 0
    # the module, fit, bspline, Trajectory and Motion all carry examples
    assert examples >= 15, examples
