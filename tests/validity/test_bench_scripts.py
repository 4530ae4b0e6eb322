"""Every benchmark script under bench/ starts: ``--help`` prints its usage and touches nothing."""

import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench"
SCRIPTS = sorted(p.name for p in BENCH.glob("*.py") if 'if __name__ == "__main__":' in p.read_text())


def test_the_suite_has_its_benchmarks():
    assert {"parity.py", "compile_speed.py", "corpus_bytes.py", "drape_gpu.py", "drape_merge.py",
            "fuzz.py", "fuzz_parsers.py"} <= set(SCRIPTS)


@pytest.mark.parametrize("script", SCRIPTS)
def test_help_prints_the_usage_and_writes_nothing(script, tmp_path):
    done = subprocess.run([sys.executable, str(BENCH / script), "--help"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "usage:" in done.stdout.lower()
    assert list(tmp_path.iterdir()) == []
