from __future__ import annotations

import json

import numpy as np
import pytest

from tests.verify.builders import bump_response, write_csv, write_ride_log
from tractor_ride_ros.verify.cli import main

T = np.arange(0.0, 10.0 + 1e-9, 0.01)


def _log(path, scale=1.0, delay=0.0):
    response = bump_response(T, scale, delay)
    return write_ride_log(
        path,
        T,
        roll=response["roll"],
        pitch=response["pitch"],
        vertical=response["vertical_acceleration"],
    )


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("logs")
    return {
        "reference": _log(folder / "reference.mcap"),
        "close": _log(folder / "close.mcap", scale=0.97),
        "far": _log(folder / "far.mcap", scale=0.8),
        "late": _log(folder / "late.mcap", delay=0.2),
    }


def test_a_close_candidate_passes_with_exit_status_zero(logs, capsys):
    assert main([str(logs["reference"]), str(logs["close"])]) == 0
    out = capsys.readouterr().out
    assert "Percentage Difference (%)" in out
    assert "Roll angle" in out and "deg" in out
    assert "3.00" in out
    assert "Verdict: PASS" in out


def test_a_distant_candidate_fails_with_exit_status_one(logs, capsys):
    assert main([str(logs["reference"]), str(logs["far"])]) == 1
    assert "Verdict: FAIL" in capsys.readouterr().out


def test_the_threshold_option_moves_the_verdict(logs):
    assert main([str(logs["reference"]), str(logs["close"]), "--threshold", "2.5"]) == 1
    assert main([str(logs["reference"]), str(logs["far"]), "--threshold", "25"]) == 0


def test_a_late_candidate_passes_the_rms_criterion_but_fails_an_nrmse_threshold(logs, tmp_path):
    out = tmp_path / "late.json"
    args = [str(logs["reference"]), str(logs["late"]), "--window", "0", "9", "--json", str(out)]
    assert main(args) == 0
    data = json.loads(out.read_text())
    assert all(signal["nrmse_percent"] > 50 for signal in data["signals"])
    assert main([*args, "--nrmse-threshold", "20"]) == 1
    assert main([*args, "--time-offset", "-0.2", "--nrmse-threshold", "1"]) == 0


def test_json_holds_si_values_and_labelled_degrees(logs, tmp_path):
    out = tmp_path / "result.json"
    assert main([str(logs["reference"]), str(logs["close"]), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["passed"] is True
    assert data["threshold_percent"] == 5.0
    roll = next(signal for signal in data["signals"] if signal["name"] == "roll")
    assert roll["unit"] == "rad"
    assert roll["rms_reference_deg"] == pytest.approx(np.degrees(roll["rms_reference"]))
    assert roll["percentage_difference_percent"] == pytest.approx(3.0, abs=1e-6)
    assert roll["peak_reference_time_s"] == pytest.approx(1.6 + 0.2, abs=0.05)


def test_plots_and_a_markdown_report_are_written(logs, tmp_path):
    plots, report = tmp_path / "plots", tmp_path / "report.md"
    args = [str(logs["reference"]), str(logs["close"]), "--plots", str(plots)]
    assert main([*args, "--report", str(report)]) == 0
    for name in ("roll", "pitch", "vertical_acceleration"):
        assert (plots / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = report.read_text()
    assert "| Tractor Responses | Unit | RMS Reference |" in text
    assert "](plots/roll.png)" in text


def test_a_csv_reference_in_trucksim_units_compares_with_a_log(logs, tmp_path, capsys):
    response = bump_response(T[::3])
    export = write_csv(
        tmp_path / "trucksim.csv",
        {
            "Time": T[::3] * 1000.0,
            "Roll": np.degrees(response["roll"]),
            "Pitch": np.degrees(response["pitch"]),
            "AAz": response["vertical_acceleration"] / 9.80665,
        },
    )
    args = [
        str(export),
        str(logs["close"]),
        "--reference-columns",
        "time=Time,roll=Roll,pitch=Pitch,vertical_acceleration=AAz",
        "--reference-units",
        "time=ms,roll=deg,pitch=deg,vertical_acceleration=g",
    ]
    assert main(args) == 0
    assert "3.00" in capsys.readouterr().out


def test_a_truncated_log_is_verified_with_a_warning(logs, tmp_path, capsys):
    data = logs["reference"].read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 3 // 4])
    status = main([str(logs["reference"]), str(cut), "--signals", "roll"])
    err = capsys.readouterr().err
    assert status in (0, 1)
    assert "warning" in err and "cut.mcap" in err
    assert err.count("is truncated") == 1


def _bad(tmp_path, logs):
    nan_csv = tmp_path / "nan.csv"
    nan_csv.write_text("time,roll\n0.0,0.0\n0.01,nan\n0.02,0.0\n")
    binary = tmp_path / "binary.bin"
    binary.write_bytes(bytes(range(256)) * 4)
    late_csv = write_csv(tmp_path / "late.csv", {"time": T + 100.0, "roll": np.zeros_like(T)})
    ref = str(logs["reference"])
    return {
        "missing file": ([ref, str(tmp_path / "absent.mcap")], "absent.mcap: no such file"),
        "not an mcap or csv": ([ref, str(binary)], "binary.bin: not a CSV text file"),
        "missing signal": ([ref, str(nan_csv), "--signals", "pitch"], "no column 'pitch'"),
        "no overlap": ([ref, str(late_csv), "--signals", "roll"], "has no overlap"),
        "nan": ([ref, str(nan_csv), "--signals", "roll"], "'roll' is nan"),
        "bad mapping": (
            [ref, str(nan_csv), "--candidate-columns", "roll"],
            "not of the form NAME=VALUE",
        ),
        "mapping for mcap": ([ref, ref, "--candidate-columns", "roll=x"], "CSV inputs only"),
        "bad threshold": ([ref, ref, "--threshold", "-1"], "--threshold"),
        "non-numeric threshold": ([ref, ref, "--threshold", "five"], "'five' is not a number"),
        "unknown signal": ([ref, ref, "--signals", "yaw"], "unknown signal 'yaw'"),
        "bad window": ([ref, ref, "--window", "5", "1"], "START must be before END"),
        "missing map file": (
            [ref, str(nan_csv), "--candidate-map", str(tmp_path / "nomap.yaml")],
            "nomap.yaml: cannot read",
        ),
    }


BAD_CASES = [
    "missing file",
    "not an mcap or csv",
    "missing signal",
    "no overlap",
    "nan",
    "bad mapping",
    "mapping for mcap",
    "bad threshold",
    "non-numeric threshold",
    "unknown signal",
    "bad window",
    "missing map file",
]


@pytest.mark.parametrize("case", BAD_CASES)
def test_bad_input_exits_with_two_and_a_message_naming_the_problem(case, logs, tmp_path, capsys):
    args, message = _bad(tmp_path, logs)[case]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err
