# The example in examples/ runs as a user runs it and writes its plot.
import os
import subprocess
import sys


def test_track_paper2_writes_a_png(source_dir, tmp_path):
    png = tmp_path / "plots" / "track_paper2.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    result = subprocess.run([sys.executable, str(source_dir / "examples" / "track_paper2.py"), str(png)],
                            capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert result.returncode == 0, result.stderr
    assert png.stat().st_size > 10000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"wrote {png}" in result.stdout
    # The grid tracker tracked the car (a line per tracker was plotted from its estimates).
    assert "grid: 0 estimates" not in result.stdout
