#!/usr/bin/env python3
"""The Python module against the command line: sample_data calibrated from numpy arrays must give
the CLI's results.yaml to 1e-9 (same threads, so the same reductions)."""
import os
import subprocess
import tempfile
import unittest

import numpy as np
import yaml

import rigcal

SOURCE = os.environ["RIGCAL_SOURCE_DIR"]
BINARY = os.environ["RIGCAL_BINARY"]
CONFIG = os.path.join(SOURCE, "sample_data", "config.yaml")
THREADS = 2


class ModuleMatchesCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        out = os.path.join(cls.tmp.name, "out")
        subprocess.run([BINARY, "calibrate", "--config", CONFIG, "--out", out, "--threads", str(THREADS), "--quiet"],
                       check=True)
        with open(os.path.join(out, "results.yaml")) as f:
            cls.cli = yaml.safe_load(f)
        config = rigcal.load_config(CONFIG)
        loaded = rigcal.load_capture(config)
        # A capture built from plain numpy arrays (copies), as a set-up script would.
        capture = {
            "mode": loaded["mode"],
            "base_poses": [(s, np.array(T)) for s, T in loaded["base_poses"]],
            "lidars": [{
                "name": l["name"],
                "initial_extrinsic": None if l["initial_extrinsic"] is None else np.array(l["initial_extrinsic"]),
                "noise": l["noise"],
                "scans": [{"stamp_ns": s["stamp_ns"], "points": np.array(s["points"], dtype=np.float32),
                           "intensity": None if s["intensity"] is None else np.array(s["intensity"])}
                          for s in l["scans"]],
            } for l in loaded["lidars"]],
        }
        cls.py = rigcal.calibrate(capture, config, num_threads=THREADS)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_status_and_lidars(self):
        self.assertEqual(self.py["status"], self.cli["status"])
        self.assertEqual(self.py["base_lidar"], self.cli["base_lidar"])
        self.assertEqual(sorted(self.py["lidars"]), sorted(self.cli["lidars"]))

    def test_extrinsics_and_covariances_match(self):
        for name, cli in self.cli["lidars"].items():
            py = self.py["lidars"][name]
            np.testing.assert_allclose(py["T_base_lidar"], np.array(cli["T_base_lidar"]), rtol=0, atol=1e-9,
                                       err_msg=name)
            cov = np.array(cli["covariance"])
            np.testing.assert_allclose(py["covariance"], cov, rtol=1e-9, atol=1e-9 * np.abs(cov).max(),
                                       err_msg=name)
            for term, cli_term in cli.get("covariance_terms", {}).items():
                c = np.array(cli_term["covariance"])
                np.testing.assert_allclose(py["covariance_terms"][term], c, rtol=1e-9,
                                           atol=1e-9 * max(np.abs(c).max(), 1e-300), err_msg=name + " " + term)
            self.assertEqual(py["limited_by"], cli.get("limited_by", ""))
            self.assertEqual(py["observability"]["ok"], cli["observability"]["ok"])
            self.assertEqual(py["features"], cli["features"])

    def test_numpy_types(self):
        T = self.py["lidars"]["left"]["T_base_lidar"]
        self.assertEqual(T.shape, (4, 4))
        self.assertEqual(self.py["lidars"]["left"]["covariance"].shape, (6, 6))

    def test_bad_capture_raises(self):
        with self.assertRaises(ValueError):
            rigcal.calibrate({"lidars": [{"name": "a", "scans": [{"stamp_ns": 0, "points": np.zeros((4, 2))}]}]})
        with self.assertRaises(rigcal.Error):
            rigcal.load_config(os.path.join(self.tmp.name, "missing.yaml"))


if __name__ == "__main__":
    unittest.main(verbosity=2)
