#!/usr/bin/python3
"""numpy side of the .npz round-trip tests (tests/unit/storage/npz_numpy_test.cpp).

  npz_roundtrip.py write DIR   numpy writes py_*.npz / py_*.npy for the C++ reader to check
  npz_roundtrip.py check DIR   numpy reads the C++-written cpp_*.npz and checks every value

Both sides fill arrays with the same formula, value[i] = (i % 97) * 0.25 - 7 cast to the dtype,
so neither side needs a golden file. Exit status 0 = all good; any mismatch raises.
"""
import sys
import numpy as np

SHAPES = {"ego_agent_past": (21, 7), "ego_agent_future": (80, 3), "neighbor_agents_past": (20, 21, 11),
          "neighbor_agents_future": (20, 80, 3), "lanes": (40, 50, 7), "crosswalks": (5, 30, 3),
          "route_lanes": (10, 50, 3)}


def pattern(shape, dtype):
    n = int(np.prod(shape))
    return ((np.arange(n) % 97) * 0.25 - 7).reshape(shape).astype(dtype)


def write(d):
    scene = {k: pattern(s, np.float32) for k, s in SHAPES.items()}
    np.savez(f"{d}/py_scene_stored.npz", map_name="py_town", token="00ff00ff00ff00ff", **scene)
    np.savez_compressed(f"{d}/py_scene_deflated.npz", map_name="py_town", token="00ff00ff00ff00ff",
                        **{k: v.astype(np.float64) for k, v in scene.items()})
    mixed = {"f4": pattern((3, 4), np.float32), "f8": pattern((3, 4), np.float64)}
    for t in ("i1", "i2", "i4", "i8"):
        mixed[t] = (np.arange(12) - 5).reshape(3, 4).astype(t)
    for t in ("u1", "u2", "u4", "u8"):
        mixed[t] = (np.arange(12) * 20).reshape(3, 4).astype(t)
    mixed["b1"] = (np.arange(12) % 3 == 0).reshape(3, 4)
    mixed["scalar"] = np.float32(2.5)
    mixed["empty"] = np.zeros((0, 5), np.float32)
    mixed["text"] = np.array("Grüße")
    np.savez_compressed(f"{d}/py_dtypes.npz", **mixed)
    pairs = {"history": pattern((6, 20, 5), np.float32), "future": pattern((6, 80, 3), np.float32),
             "source": np.array([0, 1, 2, 3, 2, 3], np.int64)}
    np.savez(f"{d}/py_pairs.npz", **pairs)
    with open(f"{d}/py_v2.npy", "wb") as f:
        np.lib.format.write_array(f, pattern((2, 3), np.float32), version=(2, 0))


def check(d):
    for name in ("cpp_scene_stored.npz", "cpp_scene_deflated.npz"):
        with np.load(f"{d}/{name}") as z:
            assert str(z["map_name"]) == "cpp_town", z["map_name"]
            assert str(z["token"]) == "0123456789abcdef", z["token"]
            for k, s in SHAPES.items():
                assert z[k].dtype == np.float32 and z[k].shape == s, (name, k, z[k].dtype, z[k].shape)
                np.testing.assert_array_equal(z[k], pattern(s, np.float32), err_msg=f"{name}:{k}")
    with np.load(f"{d}/cpp_pairs.npz") as z:
        np.testing.assert_array_equal(z["history"], pattern((4, 20, 5), np.float32))
        np.testing.assert_array_equal(z["future"], pattern((4, 80, 3), np.float32))
        assert z["source"].dtype == np.int32
        np.testing.assert_array_equal(z["source"], [1, 2, 3, 0])
    v = np.load(f"{d}/cpp_vector.npy")
    assert v.shape == (7,) and v.dtype == np.float32
    np.testing.assert_array_equal(v, pattern((7,), np.float32))
    s = np.load(f"{d}/cpp_scalar.npy")
    assert s.shape == () and float(s) == -7.0


if __name__ == "__main__":
    {"write": write, "check": check}[sys.argv[1]](sys.argv[2])
