"""The project's own golden images, run as a `lookdev test` suite (tests/golden/suite.toml): the same loading,
rendering, comparison and renderer-family rules a user's suite gets. Goldens are pinned to the llvmpipe family with
the suite's stated tolerance; on another family they compare with its renderer_tolerance, never skipped.

`pytest tests/testing/test_golden.py --regenerate-goldens` rewrites them (the same as
`lookdev test tests/golden/suite.toml --update`); on a mismatch the report with reference | new | FLIP map images
is written to tests/_failures/.
"""

from pathlib import Path

import pytest

from lookdev.testing.suite import load_suite

SUITE = load_suite(Path(__file__).parents[1] / "golden" / "suite.toml")
FAILURES = Path(__file__).parents[1] / "_failures"


@pytest.mark.gpu
@pytest.mark.golden
@pytest.mark.parametrize("name", SUITE.names)
def test_golden(name, gl_ctx, request):
    from lookdev.batch.executor import Executor
    from lookdev.testing.report import write_report
    from lookdev.testing.run import run_suite, write_goldens

    cases = SUITE.select([name])
    if request.config.getoption("--regenerate-goldens"):
        write_goldens(SUITE, run_suite(SUITE, cases, Executor(), update=True))
        return
    (result,) = run_suite(SUITE, cases, Executor())
    if not result.passed:
        FAILURES.mkdir(exist_ok=True)
        report = write_report(FAILURES / name, SUITE, [result], result.seconds, "pytest")
        pytest.fail(f"{name}: {'; '.join(result.failures)}; metrics {result.metrics}; report {report}")
    assert set(result.metrics) >= set(result.tolerance)


def test_suite_lists_the_bundled_cases():
    assert SUITE.names == ["shaderball_studio_bp_lambert", "bunny_courtyard_layered_on", "teapot_lights_bp_on_full"]
    assert SUITE.renderer_tolerance and all(case.tolerance for case in SUITE.cases)
