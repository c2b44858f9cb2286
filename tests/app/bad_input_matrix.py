#!/usr/bin/env python3
"""Runs deltacast under mpiexec with inputs a user can get wrong, and checks the project's rule:

every such run ends (no rank hangs), exits non-zero, prints exactly one line starting with
"deltacast: error:" (from rank 0, counted over every rank's output) that names the bad value,
and leaves no file behind: each case runs in a fresh, empty working folder with --output inside
it, and that folder must still be empty afterwards (no image, no *.tmp.*, no created folder).
One good run shows that the driver sees success: exit 0 and the EXR written.

Usage: bad_input_matrix.py --exe DELTACAST --ranks N -- MPIEXEC -n N [mpiexec flags...]
"""

import argparse
import concurrent.futures
import os
import re
import shutil
import stat
import subprocess
import sys
import tempfile
import time

ERROR_PREFIX = "deltacast: error:"
CASE_TIMEOUT_S = int(os.environ.get("DELTACAST_CASE_TIMEOUT_S", "60"))
# Open MPI's --tag-output prefix: "[jobid,rank]<stderr>:".
TAG = re.compile(r"^\[\d+,(\d+)\]<(stdout|stderr)>:(.*)$")
# A tag inside a line: the line reached mpirun in pieces, which other ranks' output can split.
INNER_TAG = re.compile(r"\[\d+,\d+\]<(stdout|stderr)>:")

# Options every case starts from; a case replaces (or, with None, drops) any of them.
BASE = [("--volume", "gaussian:16"), ("--image", "64x64"), ("--output", "{work}/out/frame.exr")]


class Case:
    def __init__(self, name, extra=(), replace=None, expect=(), min_ranks=1, files=None):
        self.name = name
        self.extra = list(extra)
        self.replace = replace or {}
        self.expect = list(expect)  # substrings the error line must contain
        self.min_ranks = min_ranks  # the input is only wrong from this many ranks on
        self.files = files or {}  # inputs/NAME -> text, written before the run
        self.sanitized_ok = True  # False: the case cannot run under AddressSanitizer
        self.preexec = None  # run in the launcher's process before it starts (limits)

    def args(self, ranks, work, inputs):
        def fill(text):
            return text.format(work=work, inputs=inputs, ranks=ranks, less=max(ranks - 1, 1))

        out = []
        for option, value in BASE:
            value = self.replace.get(option, value)
            if value is not None:
                out += [option, fill(value)]
        for option, value in self.replace.items():
            if option not in dict(BASE):
                out += [option, fill(value)]
        return out + [fill(a) for a in self.extra]


def _float32s(values):
    import struct
    return struct.pack("<%df" % len(values), *values)


def _gzip(data):
    import gzip
    return gzip.compress(data, mtime=0)


_NAN_VOLUME = _float32s([0.5] * 63 + [float("nan")])
# Values that do not compress away, so that half of the stream is really missing.
_TRUNCATED_GZIP = _gzip(_float32s([((i * 7919) % 1009) / 1009.0 for i in range(64)]))
_TRUNCATED_GZIP = _TRUNCATED_GZIP[: len(_TRUNCATED_GZIP) // 2]
_NRRD_HEADER = "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 4 4\nendian: little\nencoding: {enc}\n\n"
# The malformed files of the I/O issue, each a volume every rank opens and reads its block of.
FILE_CASES = [
    Case("volume_file_missing", replace={"--volume": "{inputs}/none.raw"},
         extra=["--dims", "4,4,4", "--type", "uint8"], expect=["none.raw"]),
    Case("raw_size_not_dims_times_type", replace={"--volume": "{inputs}/short.raw"},
         extra=["--dims", "4,4,4", "--type", "uint16"], files={"short.raw": b"\0" * 100},
         expect=["short.raw", "128"]),
    Case("raw_dims_zero", replace={"--volume": "{inputs}/v.raw"},
         extra=["--dims", "0,4,4", "--type", "uint8"], files={"v.raw": b"\0" * 64},
         expect=["--dims", "0,4,4"]),
    Case("raw_file_missing_without_dims", replace={"--volume": "{inputs}/none.raw"},
         expect=["none.raw", "cannot open it"]),
    Case("raw_without_type", replace={"--volume": "{inputs}/v.raw"}, extra=["--dims", "4,4,4"],
         files={"v.raw": b"\0" * 64}, expect=["--type"]),
    Case("raw_nan_value", replace={"--volume": "{inputs}/nan.raw"},
         extra=["--dims", "4,4,4", "--type", "float32"], files={"nan.raw": _NAN_VOLUME},
         expect=["nan.raw", "NaN"]),
    Case("nrrd_unknown_type", replace={"--volume": "{inputs}/bad.nrrd"},
         files={"bad.nrrd": _NRRD_HEADER.replace("float", "complex").format(enc="raw").encode()
                + b"\0" * 256},
         expect=["bad.nrrd", "complex"]),
    Case("nrrd_claims_more_data", replace={"--volume": "{inputs}/big.nrrd"},
         files={"big.nrrd": _NRRD_HEADER.format(enc="raw").encode() + b"\0" * 100},
         expect=["big.nrrd"]),
    Case("nrrd_truncated_gzip", replace={"--volume": "{inputs}/cut.nrrd"},
         files={"cut.nrrd": _NRRD_HEADER.format(enc="gzip").encode() + _TRUNCATED_GZIP},
         expect=["cut.nrrd"]),
    Case("node_costs_nan", extra=["--node", "{inputs}/node.json"],
         files={"node.json": '{"ray_s": NaN}'}, expect=["--node", "node.json"]),
    Case("node_costs_negative", extra=["--node", "{inputs}/node.json"],
         files={"node.json": '{"frame_s": 0, "ray_s": 1e-5, "sample_s": -1, "shading_s": 0, "interpolated_s": 0,'
                             ' "over_s": 0, "pack_s": 0, "unpack_s": 0}'},
         expect=["--node", "sample_s"]),
    Case("sources_with_a_file_volume", replace={"--volume": "{inputs}/v.raw"},
         extra=["--dims", "4,4,4", "--type", "uint8", "--sources", "{inputs}/s.json"],
         files={"v.raw": b"\0" * 64, "s.json": '{"points": []}'}, expect=["--sources"]),
]

# Every remaining option given a value out of range or unknown: one line naming the option.
OPTION_CASES = [Case("option" + opt.replace("-", "_"), [opt, value], expect=[opt]) for opt, value in [
    ("--step", "0"), ("--threads", "0"), ("--wire", "rgb565"), ("--octree", "maybe"),
    ("--adaptive", "yes"), ("--adaptive-lattice", "3"), ("--adaptive-tolerance", "-1"),
    ("--frames", "0"), ("--exr-type", "int"), ("--network-time", "later"),
    ("--topology", "ring"), ("--link-mbps", "0"), ("--surface-opacity", "0"),
    ("--surface-colour", "2,0,0"), ("--tf-range", "1,0"), ("--ortho", "-1"), ("--assign", "spiral"),
    ("--exchange", "smoke-signals"), ("--shininess", "0"), ("--opacity-unit", "0"),
    ("--hop-latency-us", "-1"), ("--node-channel-mbps", "0"), ("--receive-overhead-us", "-1"),
    ("--node", "i960"), ("--composite", "radix-2"),
    ("--sparse", "yes"), ("--algorithm", "hybrid"), ("--cache", "-1")]]

BAD_CASES = FILE_CASES + OPTION_CASES + [
    Case("unknown_option", ["--bogus"], expect=["--bogus"]),
    Case("image_partition_with_binary_swap",
         ["--algorithm", "image", "--composite", "binary-swap"],
         expect=["--composite binary-swap", "--algorithm image"]),
    Case("misspelled_option", ["--frams", "2"], expect=["--frams", "did you mean --frames?"]),
    Case("missing_value", ["--region"], expect=["--region"]),
    Case("blocks_product", ["--blocks", "3,1,1"], expect=["--blocks 3,1,1"]),
    Case("blocks_past_voxels_along_x",
         replace={"--volume": "gaussian:{less}x8x8", "--blocks": "{ranks},1,1"},
         expect=["--blocks", "along x"], min_ranks=2),
    Case("region_zero", ["--region", "0"], expect=["--region 0"]),
    Case("region_larger_than_image", ["--region", "1000"], replace={"--image": "256x256"},
         expect=["--region 1000"]),
    Case("image_zero", replace={"--image": "0x0"}, expect=["--image 0x0"]),
    Case("image_not_a_size", replace={"--image": "64by64"}, expect=["--image 64by64"]),
    Case("volume_unknown", replace={"--volume": "cube"}, expect=["--volume cube"]),
    Case("more_ranks_than_voxels", replace={"--volume": "gaussian:1x1x2"},
         expect=["2 voxels", "gaussian:1x1x2"], min_ranks=3),
    Case("mode_unknown", ["--mode", "foo"], expect=["--mode 'foo'"]),
    Case("art_2", ["--art", "2"], expect=["--art 2"]),
    Case("fovy_0", ["--fovy", "0"], expect=["--fovy 0"]),
    Case("eye_is_look_at", ["--eye", "0.5,0.5,0.5", "--look-at", "0.5,0.5,0.5"],
         expect=["--look-at", "0.5,0.5,0.5"]),
    Case("up_along_view", ["--eye", "0.5,0.5,3", "--up", "0,0,1"], expect=["--up", "0,0,1"]),
    Case("sources_missing", ["--sources", "{inputs}/missing.json"],
         expect=["--sources", "missing.json"]),
    Case("sources_bad_json", ["--sources", "{inputs}/bad.json"],
         files={"bad.json": '{"points": [{"centre": [0.5, 0.5'},
         expect=["--sources", "bad.json"]),
    Case("tf_missing", ["--mode", "dvr", "--tf", "{inputs}/missing.tf"],
         expect=["--tf", "missing.tf"]),
    Case("tf_malformed", ["--mode", "dvr", "--tf", "{inputs}/bad.tf"],
         files={"bad.tf": "0 0 0 0 0\n1 1 1 1\n"}, expect=["--tf", "bad.tf"]),
    Case("tf_unknown_preset", ["--mode", "dvr", "--tf", "ct-lung"],
         expect=["--tf ct-lung", "preset"]),
    Case("camera_path_missing", ["--camera-path", "{inputs}/missing.path"],
         expect=["--camera-path", "missing.path"]),
    Case("camera_path_malformed", ["--camera-path", "{inputs}/bad.path"],
         files={"bad.path": "0 0.5,0.5,3 0.5,0.5,0.5 0,1,0 30\n1 0.5,0.5 0.5,0.5,0.5 0,1,0 30\n"},
         expect=["--camera-path", "bad.path", "line 2"]),
    Case("camera_path_times_not_increasing", ["--camera-path", "{inputs}/order.path"],
         files={"order.path": "1 0.5,0.5,3 0.5,0.5,0.5 0,1,0 30\n0 0.5,0.5,2 0.5,0.5,0.5 0,1,0 30\n"},
         expect=["--camera-path", "order.path", "line 2"]),
    Case("camera_path_with_orbit", ["--camera-path", "{inputs}/ok.path", "--orbit", "5"],
         files={"ok.path": "0 0.5,0.5,3 0.5,0.5,0.5 0,1,0 30\n"},
         expect=["--orbit", "--camera-path"]),
    Case("camera_path_with_eye", ["--camera-path", "{inputs}/ok.path", "--eye", "1,1,3"],
         files={"ok.path": "0 0.5,0.5,3 0.5,0.5,0.5 0,1,0 30\n"},
         expect=["--eye", "--camera-path"]),
    Case("dump_local_under_regular_file", ["--dump-local", "{inputs}/blocker/dump"],
         files={"blocker": "a regular file\n"}, expect=["--dump-local", "blocker"]),
    Case("dump_local_is_a_file", ["--dump-local", "{inputs}/blocker"],
         files={"blocker": "a regular file\n"}, expect=["--dump-local", "not a folder"]),
    Case("output_under_regular_file", replace={"--output": "{inputs}/blocker/frame.exr"},
         files={"blocker": "a regular file, not a folder\n"}, expect=["--output", "blocker"]),
    Case("output_is_folder", replace={"--output": "{inputs}"}, expect=["--output", "folder"]),
    Case("output_bad_pattern", replace={"--output": "{work}/out/frame%s.exr"},
         expect=["--output", "frame%s.exr"]),
    Case("output_two_patterns", ["--frames", "2"],
         replace={"--output": "{work}/out/f%d_%d.exr"}, expect=["--output", "f%d_%d.exr"]),
    Case("png_bad_pattern", ["--png", "{work}/out/p%s.png"], expect=["--png", "p%s.png"]),
    Case("report_unknown_format", ["--report", "foo.txt"], expect=["--report foo.txt"]),
    Case("report_under_regular_file", ["--report", "{inputs}/blocker/r.json"],
         files={"blocker": "a regular file\n"}, expect=["--report", "blocker"]),
    Case("mesh_too_small", ["--mesh", "1x2"], expect=["--mesh 1x2"], min_ranks=3),
    Case("mesh_malformed", ["--mesh", "2by2"], expect=["--mesh 2by2"]),
]
# --- Hostile numbers, sizes and echoes (issue 13 items 1-3, 11, 12) -------------------------------
def _hostile_number_cases():
    import struct
    nrrd = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n"
    floats = "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 4 4\nendian: little\nencoding: gzip\n\n"
    data = _float32s([i / 64.0 for i in range(64)])
    huge = struct.pack("<64f", *([3.4e38] * 32 + [-3.4e38] * 32))
    narrow = struct.pack("<64f", *([0.0] * 32 + [1e-36] * 32))
    raw = ["--dims", "4,4,4", "--type", "float32", "--mode", "dvr"]
    deep = '{"points": ' + "[" * 100000 + "]" * 100000 + "}"
    long_value = '{"points": [{"centre": "' + "x" * 20000 + '", "amplitude": 1, "sigma": 0.1}]}'
    return [
        # 1: value spans that make the step table's scale infinite or NaN, and spacings that
        # vanish as floats
        Case("tf_span_below_float", ["--mode", "dvr", "--tf", "{inputs}/t.tf"],
             files={"t.tf": "0 0 0 0 0\n1e-36 1 1 1 0.5\n"}, expect=["--tf", "t.tf", "span"]),
        Case("tf_span_beyond_float", ["--mode", "dvr", "--tf", "{inputs}/t.tf"],
             files={"t.tf": "-3e38 0 0 0 0\n3e38 1 1 1 0.5\n"}, expect=["--tf", "t.tf", "span"]),
        Case("tf_range_beyond_float", ["--mode", "dvr", "--tf-range", "-3e38,3e38"],
             expect=["--tf-range", "-3e38,3e38"]),
        Case("tf_range_below_float", ["--mode", "dvr", "--tf-range", "0,1e-36"],
             expect=["--tf-range", "0,1e-36"]),
        Case("volume_values_beyond_float", raw, replace={"--volume": "{inputs}/huge.raw"},
             files={"huge.raw": huge},
             expect=["--volume", "huge.raw", "--tf-range"]),
        Case("volume_values_span_below_float", raw, replace={"--volume": "{inputs}/narrow.raw"},
             files={"narrow.raw": narrow},
             expect=["--volume", "narrow.raw", "--tf-range"]),
        Case("nrrd_spacing_below_float", replace={"--volume": "{inputs}/s.nrrd"},
             files={"s.nrrd": (nrrd + "spacings: 1e-300 1 1\n\n").encode() + b"\0" * 64},
             expect=["s.nrrd", "spacings"]),
        Case("nrrd_origin_beyond_float", replace={"--volume": "{inputs}/o.nrrd"},
             files={"o.nrrd": (nrrd + "space origin: (1e300,0,0)\n\n").encode() + b"\0" * 64},
             expect=["o.nrrd", "space origin"]),
        Case("raw_spacing_below_float", ["--dims", "4,4,4", "--type", "uint8", "--spacing", "1e-40"],
             replace={"--volume": "{inputs}/v.raw"}, files={"v.raw": b"\0" * 64},
             expect=["--spacing", "1e-40"]),
        # 2: JSON nested too deep to print or free, and values too long to echo
        Case("sources_nested_100k_deep", ["--sources", "{inputs}/deep.json"],
             files={"deep.json": deep}, expect=["--sources", "deep.json", "deeper"]),
        Case("sources_long_value_echoed_short", ["--sources", "{inputs}/long.json"],
             files={"long.json": long_value}, expect=["--sources", "long.json", 'xxx"...']),
        # 3: sizes computed from input that overflow
        Case("nrrd_byte_skip_overflows", replace={"--volume": "{inputs}/k.nrrd"},
             files={"k.nrrd": (nrrd + "byte skip: 9223372036854775807\n\n").encode() + b"\0" * 64},
             expect=["k.nrrd", "byte skip"]),
        Case("raw_header_skip_overflows", ["--dims", "4,4,4", "--type", "uint8",
                                           "--header-skip", "9223372036854775807"],
             replace={"--volume": "{inputs}/v.raw"}, files={"v.raw": b"\0" * 64},
             expect=["--header-skip"]),
        Case("blocks_product_wraps", ["--blocks", "769546,494770,48448661"],
             expect=["--blocks 769546,494770,48448661"]),
        Case("output_pattern_width_overflows", replace={"--output": "{work}/out/f%03000000000d.exr"},
             expect=["--output", "f%03000000000d.exr"]),
        # 11: misleading messages, silent saturation, raw echoes
        Case("eye_distance_overflows", ["--eye", "3e38,3e38,3e38"], expect=["--eye", "apart"]),
        Case("up_length_overflows", ["--up", "1e30,1e30,0"], expect=["--up", "length"]),
        Case("blocks_negative", ["--blocks", "-1,-1,1"], expect=["--blocks -1,-1,1", "below 1"]),
        Case("seed_negative", ["--seed", "-1"], expect=["--seed", "-1"]),
        Case("seed_past_2_64", ["--seed", "18446744073709551616"], expect=["--seed"]),
        Case("seed_not_whole", ["--seed", "1e23"], expect=["--seed", "1e23"]),
        Case("hop_latency_infinite", ["--hop-latency-us", "inf", "--emulate-network"],
             expect=["--hop-latency-us"]),
        Case("message_overhead_infinite", ["--message-overhead-us", "inf"],
             expect=["--message-overhead-us"]),
        Case("hop_latency_past_a_second", ["--hop-latency-us", "1e300", "--emulate-network"],
             expect=["--hop-latency-us"]),
        Case("link_bandwidth_vanishing", ["--link-mbps", "1e-300"], expect=["--link-mbps"]),
        Case("fovy_too_narrow_for_the_default_eye", ["--fovy", "1e-30"], expect=["--fovy"]),
        Case("nrrd_escape_sequence_echoed_escaped", replace={"--volume": "{inputs}/e.nrrd"},
             files={"e.nrrd": b"NRRD0004\ntype: \x1b[31mred\ndimension: 3\nsizes: 4 4 4\n"
                              b"encoding: raw\n\n" + b"\0" * 64},
             expect=["e.nrrd", "\\x1b[31mred"]),
        Case("tf_long_line_echoed_short", ["--mode", "dvr", "--tf", "{inputs}/long.tf"],
             files={"long.tf": "0 0 0 0 0\n" + "1 " * 100000 + "\n"},
             expect=["--tf", "long.tf", "..."]),
        # 12: gzip data that go on past the stream or past the header's size
        Case("nrrd_gzip_trailing_garbage", replace={"--volume": "{inputs}/t.nrrd"},
             files={"t.nrrd": floats.encode() + _gzip(data) + b"garbage!"},
             expect=["t.nrrd", "after the end of the gzip data"]),
        Case("nrrd_gzip_inflates_too_far", replace={"--volume": "{inputs}/l.nrrd"},
             files={"l.nrrd": floats.encode() + _gzip(data + b"\0" * 100000)},
             expect=["l.nrrd", "more than the 256 bytes"]),
    ]


BAD_CASES += _hostile_number_cases()

if hasattr(os, "geteuid") and os.geteuid() != 0:
    # root may write anywhere, so this case can only be made by another user
    BAD_CASES.append(Case("output_unwritable_folder", replace={"--output": "{inputs}/ro/f.exr"},
                          files={"ro/": ""}, expect=["--output", "not writable"]))



# ---------------------------------------------------------------------------------------------
# Files that are not the output: outputs that are links, devices, FIFOs, inputs or each other;
# inputs that are FIFOs or devices; output names found bad only late. Besides the usual checks,
# every file and link under inputs/ must be as it was (no link followed, no input replaced).

class Link:
    """An entry of Case.files made as a symbolic link to `target`."""
    def __init__(self, target):
        self.target = target


class Fifo:
    """An entry of Case.files made as a FIFO (nothing ever writes to it)."""


class Dir:
    """An entry of Case.files made as an ordinary folder."""


_NHDR = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: {data}\n"
_RAW = ["--dims", "4,4,4", "--type", "uint8"]
_VICTIM = {"victim.txt": "precious: must stay as it is\n"}
_NOT_REGULAR = "only replaces regular files"


def _fs_case(name, extra=(), replace=None, expect=(), files=None, min_ranks=1):
    return Case("fs_" + name, extra, replace, expect, min_ranks, files)


FILE_SAFETY_CASES = [
    # Outputs that exist and are not regular files: refused, never replaced or written through.
    _fs_case("output_is_link", replace={"--output": "{inputs}/link.exr"},
             files=dict(_VICTIM, **{"link.exr": Link("victim.txt")}),
             expect=["--output", "symbolic link", _NOT_REGULAR]),
    _fs_case("output_is_dangling_link", replace={"--output": "{inputs}/link.exr"},
             files={"link.exr": Link("made_by_deltacast.exr")}, expect=["--output", "symbolic link"]),
    _fs_case("output_links_to_dev_full", replace={"--output": "{inputs}/full.exr"},
             files={"full.exr": Link("/dev/full")}, expect=["--output", "full.exr", "symbolic link"]),
    _fs_case("png_links_to_dev_stdout", ["--png", "{inputs}/out.png"],
             files={"out.png": Link("/dev/stdout")}, expect=["--png", "out.png", "link"]),
    _fs_case("output_is_fifo", replace={"--output": "{inputs}/pipe.exr"}, files={"pipe.exr": Fifo()},
             expect=["--output", "FIFO"]),
    _fs_case("report_is_link", ["--report", "{inputs}/r.json"],
             files=dict(_VICTIM, **{"r.json": Link("victim.txt")}), expect=["--report", "link"]),
    _fs_case("later_frame_is_link", ["--frames", "3"], replace={"--output": "{inputs}/f%d.exr"},
             files=dict(_VICTIM, **{"f2.exr": Link("victim.txt")}),
             expect=["--output", "frame 2", "f2.exr", "symbolic link"]),
    _fs_case("dump_local_file_is_link", ["--dump-local", "{inputs}/dump"],
             files=dict(_VICTIM, **{"dump/": Dir(), "dump/frame.0000.rank.0000.exr":
                                    Link("../victim.txt")}),
             expect=["--dump-local", "frame.0000.rank.0000.exr", "symbolic link"]),
    # Outputs over inputs or over each other, however the path is spelt.
    # (--output must end in .exr and --png in .png, so a volume can only be met by a hard link.)
    _fs_case("output_is_volume_spelt_otherwise",
             replace={"--volume": "{inputs}/v.raw", "--output": "{inputs}/alias/./hard.exr"},
             extra=_RAW, files={"v.raw": b"\1" * 64, "alias": Link("."), "hard.exr": "hardlink:v.raw"},
             expect=["--output", "same file as --volume"]),
    _fs_case("output_is_nrrd_data_file",
             replace={"--volume": "{inputs}/v.nhdr", "--output": "{inputs}/v.exr"},
             files={"v.nhdr": _NHDR.format(data="v.exr"), "v.exr": b"\1" * 64},
             expect=["--output", "data file of --volume"]),
    _fs_case("png_is_volume", ["--png", "{inputs}/hard.png"] + _RAW,
             replace={"--volume": "{inputs}/v.raw"},
             files={"v.raw": b"\1" * 64, "hard.png": "hardlink:v.raw"},
             expect=["--png", "same file as --volume"]),
    _fs_case("report_is_sources", ["--sources", "{inputs}/s.json", "--report", "{inputs}/s.json"],
             files={"s.json": '{"points": [{"centre": [0.5, 0.5, 0.5], "amplitude": 1, '
                              '"sigma": 0.1}]}'},
             expect=["--report", "same file as --sources"]),
    _fs_case("output_is_camera_path", ["--camera-path", "{inputs}/c.exr"],
             replace={"--output": "{inputs}/c.exr"},
             files={"c.exr": "0 0.5,0.5,3 0.5,0.5,0.5 0,1,0 30\n"},
             expect=["--output", "same file as --camera-path"]),
    _fs_case("output_is_tf", ["--mode", "dvr", "--tf", "{inputs}/t.exr"],
             replace={"--output": "{inputs}/t.exr"}, files={"t.exr": "0 0 0 0 0\n1 1 1 1 0.5\n"},
             expect=["--output", "same file as --tf"]),
    _fs_case("report_is_node_costs", ["--node", "{inputs}/node.json", "--report", "{inputs}/node.json"],
             files={"node.json": '{"frame_s": 0, "ray_s": 1e-5, "sample_s": 1e-6, "shading_s": 0, '
                                 '"interpolated_s": 0, "over_s": 0, "pack_s": 0, "unpack_s": 0}'},
             expect=["--report", "same file as --node"]),
    _fs_case("node_costs_is_fifo", ["--node", "{inputs}/node.json"], files={"node.json": Fifo()},
             expect=["--node", "node.json"]),
    _fs_case("output_is_hard_link_to_volume",
             replace={"--volume": "{inputs}/v.raw", "--output": "{inputs}/hard.exr"},
             extra=_RAW, files={"v.raw": b"\1" * 64, "hard.exr": "hardlink:v.raw"},
             expect=["--output", "same file as --volume"]),
    # Names of the wrong kind: the same file as another output cannot be spelt any more.
    _fs_case("png_not_png", ["--png", "{work}/out/frame.exr"],
             expect=["--png", "frame.exr does not end in .png"]),
    _fs_case("png_pattern_not_png", ["--frames", "2", "--png", "{work}/out/f%d.PNG"],
             expect=["--png", "f%d.PNG does not end in .png"]),
    _fs_case("output_not_exr", replace={"--output": "{work}/out/r.json"},
             expect=["--output", "r.json does not end in .exr"]),
    _fs_case("output_without_extension", replace={"--output": "{work}/out/.exr"},
             expect=["--output", ".exr does not end in .exr"]),
    # Outputs that exist, without --overwrite: refused, left as they are.
    _fs_case("output_exists", replace={"--output": "{inputs}/old.exr"},
             files={"old.exr": "precious\n"},
             expect=["old.exr exists: give --overwrite to replace it, or another --output"]),
    _fs_case("later_frame_exists", ["--frames", "3"], replace={"--output": "{inputs}/f%d.exr"},
             files={"f2.exr": "precious\n"},
             expect=["f2.exr exists: give --overwrite to replace it, or another --output"]),
    _fs_case("png_exists", ["--png", "{inputs}/old.png"], files={"old.png": "precious\n"},
             expect=["old.png exists: give --overwrite to replace it, or another --png"]),
    _fs_case("report_exists", ["--report", "{inputs}/old.json"], files={"old.json": "{}\n"},
             expect=["old.json exists: give --overwrite to replace it, or another --report"]),
    _fs_case("dump_local_file_exists", ["--dump-local", "{inputs}/dump"],
             files={"dump/": Dir(), "dump/frame.0000.rank.0000.exr": "precious\n"},
             expect=["frame.0000.rank.0000.exr exists: give --overwrite to replace it, "
                     "or another --dump-local folder"]),
    _fs_case("output_is_a_local_image", ["--dump-local", "{work}/out"],
             replace={"--output": "{work}/out/frame.0000.rank.0000.exr"},
             expect=["--output", "--dump-local"]),
    _fs_case("dump_local_over_volume", ["--dump-local", "{inputs}"] + _RAW,
             replace={"--volume": "{inputs}/v.raw"},
             files={"v.raw": b"\1" * 64, "frame.0000.rank.0000.exr": "hardlink:v.raw"},
             expect=["--dump-local", "same file as --volume"]),
    # Inputs that are FIFOs or devices: refused at once, never waited on.
    _fs_case("volume_raw_is_fifo", replace={"--volume": "{inputs}/v.raw"}, extra=_RAW,
             files={"v.raw": Fifo()}, expect=["v.raw", "FIFO"]),
    _fs_case("volume_nrrd_is_fifo", replace={"--volume": "{inputs}/v.nrrd"},
             files={"v.nrrd": Fifo()}, expect=["v.nrrd", "FIFO"]),
    _fs_case("nrrd_data_file_is_fifo", replace={"--volume": "{inputs}/v.nhdr"},
             files={"v.nhdr": _NHDR.format(data="v.dat"), "v.dat": Fifo()}, expect=["v.dat", "FIFO"]),
    _fs_case("nrrd_data_file_is_dev_zero", replace={"--volume": "{inputs}/v.nhdr"},
             files={"v.nhdr": _NHDR.format(data="/dev/zero")},
             expect=["/dev/zero", "character device"]),
    _fs_case("volume_raw_links_to_dev_zero", replace={"--volume": "{inputs}/z.raw"}, extra=_RAW,
             files={"z.raw": Link("/dev/zero")}, expect=["z.raw", "character device"]),
    _fs_case("sources_is_fifo", ["--sources", "{inputs}/s.json"], files={"s.json": Fifo()},
             expect=["--sources", "s.json", "FIFO"]),
    _fs_case("camera_path_is_fifo", ["--camera-path", "{inputs}/c.path"],
             files={"c.path": Fifo()}, expect=["--camera-path", "c.path", "FIFO"]),
    _fs_case("tf_is_fifo", ["--mode", "dvr", "--tf", "{inputs}/t.tf"], files={"t.tf": Fifo()},
             expect=["--tf", "t.tf", "FIFO"]),
    # Output names that used to fail only after rendering.
    _fs_case("output_name_too_long", replace={"--output": "{work}/out/" + "n" * 300 + ".exr"},
             expect=["--output", "304 bytes"]),
    _fs_case("png_name_too_long", ["--png", "{work}/out/" + "p" * 260 + ".png"],
             expect=["--png", "264 bytes"]),
    _fs_case("report_name_too_long", ["--report", "{work}/" + "r" * 260 + ".json"],
             expect=["--report", "265 bytes"]),
    _fs_case("output_pattern_in_folder", ["--frames", "2"],
             replace={"--output": "{work}/o%d/f.exr"}, expect=["--output", "folder part"]),
    _fs_case("png_pattern_in_folder", ["--frames", "2", "--png", "{work}/p%02d/f.png"],
             expect=["--png", "folder part"]),
    _fs_case("dump_local_unwritable", ["--dump-local", "/proc/deltacast_dump"],
             expect=["--dump-local", "/proc/deltacast_dump"]),
    _fs_case("output_folder_unwritable", replace={"--output": "/proc/deltacast.exr"},
             expect=["--output", "not writable"]),
]


def _rlimit_as(limit_bytes):
    """A preexec_fn that limits mpiexec and the ranks it starts to limit_bytes of address space."""
    def apply():
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))
    return apply


# Memory found short before any is allocated: one line naming the need and the limit.
MEMORY_CASES = [
    _fs_case("memory_image_too_large", replace={"--image": "32768x32768"},
             expect=["not enough memory", "--image 32768x32768"]),
    _fs_case("memory_volume_too_large", replace={"--volume": "gaussian:4096"},
             expect=["not enough memory", "block with ghosts"]),
    _fs_case("memory_over_rlimit_as", replace={"--image": "8192x8192"},
             expect=["not enough memory", "RLIMIT_AS"]),
]
MEMORY_CASES[-1].preexec = _rlimit_as(3 << 30)
# AddressSanitizer reserves terabytes of shadow address space at start, so under an address-space
# limit a sanitized build aborts before main; the case is for the plain build.
MEMORY_CASES[-1].sanitized_ok = False
BAD_CASES += FILE_SAFETY_CASES + MEMORY_CASES


def make_input_files(case, inputs):
    """Creates case.files under inputs: text, bytes, Link, Fifo, Dir, "hardlink:NAME"."""
    for name, what in sorted(case.files.items(), key=lambda kv: isinstance(kv[1], (Link, str))):
        path = os.path.join(inputs, name.rstrip("/"))
        if isinstance(what, Dir):
            os.makedirs(path, exist_ok=True)
        elif isinstance(what, Link):
            os.symlink(what.target, path)
        elif isinstance(what, Fifo):
            os.mkfifo(path)
        elif isinstance(what, str) and what.startswith("hardlink:"):
            os.link(os.path.join(inputs, what[len("hardlink:"):]), path)
        elif name.endswith("/"):
            os.makedirs(path)
            os.chmod(path, stat.S_IRUSR | stat.S_IXUSR)
        else:
            with open(path, "wb" if isinstance(what, bytes) else "w") as f:
                f.write(what)


def snapshot(folder):
    """Every entry under folder: its kind and, for links their target, for files their bytes."""
    seen = {}
    for dirpath, dirnames, filenames in os.walk(folder):
        for name in dirnames + filenames:
            path = os.path.join(dirpath, name)
            st = os.lstat(path)
            if stat.S_ISLNK(st.st_mode):
                seen[path] = ("link", os.readlink(path))
            elif stat.S_ISREG(st.st_mode):
                with open(path, "rb") as f:
                    seen[path] = ("file", f.read(), st.st_ino)
            else:
                seen[path] = (stat.S_IFMT(st.st_mode),)
    return seen
# ---------------------------------------------------------------------------------------------

GOOD_CASE = Case("good_run", ["--region", "16"])


def run(launcher, exe, case, ranks, root):
    """Runs one case in fresh folders under root; returns (rc, lines, work, inputs, seconds)."""
    work = os.path.join(root, case.name, "work")
    inputs = os.path.join(root, case.name, "inputs")
    os.makedirs(work)
    os.makedirs(inputs)
    make_input_files(case, inputs)
    before = snapshot(inputs)
    cmd = ["timeout", str(CASE_TIMEOUT_S)] + launcher + ["--tag-output", exe]
    cmd += case.args(ranks, work, inputs)
    start = time.monotonic()
    proc = subprocess.run(cmd, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, timeout=CASE_TIMEOUT_S + 30,
                          preexec_fn=case.preexec)
    seconds = time.monotonic() - start
    lines = proc.stdout.splitlines() + proc.stderr.splitlines()
    if snapshot(inputs) != before:
        lines.append("CHANGED: a file, link or folder beside the inputs was changed")
    return proc.returncode, lines, work, inputs, seconds, cmd


def error_lines(lines):
    """(rank or None, text) of every line starting with the error prefix, tag removed."""
    found = []
    for line in lines:
        m = TAG.match(line)
        rank, text = (int(m.group(1)), m.group(3)) if m else (None, line)
        if text.startswith(ERROR_PREFIX):
            found.append((rank, text))
    return found


def left_behind(folder, expected):
    """Paths under folder other than `expected` (relative names), temporaries included."""
    extra = []
    for dirpath, dirnames, filenames in os.walk(folder):
        for name in dirnames + filenames:
            rel = os.path.relpath(os.path.join(dirpath, name), folder)
            if rel not in expected:
                extra.append(rel)
    return sorted(extra)


def check_bad(case, rc, lines, work, inputs):
    problems = []
    if rc == 124:
        problems.append("did not end within %d s (a rank hangs)" % CASE_TIMEOUT_S)
    elif rc == 0:
        problems.append("exit status 0")
    errors = error_lines(lines)
    if len(errors) != 1:
        problems.append("%d lines start with '%s', want 1" % (len(errors), ERROR_PREFIX))
    for rank, text in errors:
        if rank not in (None, 0):
            problems.append("error line from rank %d: %s" % (rank, text))
    for _, text in errors:
        if INNER_TAG.search(text):
            problems.append("error line written in pieces: " + text)
    if errors:
        for want in case.expect:
            if want not in errors[0][1]:
                problems.append("error line does not name '%s'" % want)
    stray = left_behind(work, set())
    if stray:
        problems.append("left in the working folder: " + ", ".join(stray))
    if any(line.startswith("CHANGED: ") for line in lines):
        problems.append("a file, link or folder beside the inputs was changed")
    stray_inputs = left_behind(inputs, {n.rstrip("/") for n in case.files})
    if stray_inputs:
        problems.append("left beside the inputs: " + ", ".join(stray_inputs))
    return problems


def check_good(rc, lines, work):
    problems = []
    if rc != 0:
        problems.append("exit status %d" % rc)
    errors = error_lines(lines)
    if errors:
        problems.append("error lines: " + " | ".join(t for _, t in errors))
    if not os.path.isfile(os.path.join(work, "out", "frame.exr")):
        problems.append("out/frame.exr not written")
    stray = left_behind(work, {"out", os.path.join("out", "frame.exr")})
    if stray:
        problems.append("unexpected files: " + ", ".join(stray))
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--exe", required=True, help="the deltacast executable")
    parser.add_argument("--ranks", type=int, required=True, help="ranks the launcher starts")
    parser.add_argument("--jobs", type=int, default=4, help="cases run at the same time")
    parser.add_argument("--sanitized", action="store_true",
                        help="the executable is built with AddressSanitizer")
    parser.add_argument("launcher", nargs=argparse.REMAINDER,
                        help="-- then the mpiexec command line without the program")
    a = parser.parse_args()
    exe = os.path.abspath(a.exe)  # the runs start in their own folders
    launcher = a.launcher[1:] if a.launcher[:1] == ["--"] else a.launcher
    if not launcher:
        parser.error("give the mpiexec command after --")
    os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    # A rank that exits non-zero makes Open MPI end the job: it sends the ranks SIGTERM and,
    # odls_base_sigkill_timeout seconds later (default 1), SIGKILL, and that wait is taken even
    # when every rank has already exited (a 1-rank run that exits 2 took 2.5 s here, 0.7 s without
    # it). Every bad case ends that way. Without the wait a rank that had not ended on its own is
    # killed at once, so a file it would have left behind stays there and fails the case.
    os.environ.setdefault("OMPI_MCA_odls_base_sigkill_timeout", "0")

    root = tempfile.mkdtemp(prefix="deltacast_bad_input.np%d." % a.ranks)
    failures = 0
    try:
        def runs_here(c):
            return a.ranks >= c.min_ranks and (c.sanitized_ok or not a.sanitized)

        cases = [(c, True) for c in BAD_CASES if runs_here(c)] + [(GOOD_CASE, False)]
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(a.jobs, 1)) as pool:
            runs = [pool.submit(run, launcher, exe, case, a.ranks, root) for case, _ in cases]
        for (case, bad), done in zip(cases, runs):
            rc, lines, work, inputs, seconds, cmd = done.result()
            problems = check_bad(case, rc, lines, work, inputs) if bad else check_good(
                rc, lines, work)
            verdict = "FAIL" if problems else "ok"
            errors = error_lines(lines)
            shown = errors[0][1] if errors else "(no error line)"
            print("%-4s %-28s rc=%-3d %5.1fs  %s" % (verdict, case.name, rc, seconds,
                                                   shown if bad else "(good run)"))
            if problems:
                failures += 1
                print("     command: " + " ".join(cmd))
                for p in problems:
                    print("     - " + p)
                for line in lines[:12]:
                    print("     | " + line)
        skipped = [c.name for c in BAD_CASES if a.ranks < c.min_ranks]
        if skipped:
            print("not wrong at %d rank(s), so not run: %s" % (a.ranks, ", ".join(skipped)))
        if a.sanitized:
            limited = [c.name for c in BAD_CASES if not c.sanitized_ok]
            print("not run under AddressSanitizer (an address-space limit): " + ", ".join(limited))
    finally:
        for dirpath, dirnames, _ in os.walk(root):
            for d in dirnames:
                os.chmod(os.path.join(dirpath, d), stat.S_IRWXU)
        shutil.rmtree(root, ignore_errors=True)
    print("%d of %d cases failed at %d rank(s)" % (failures, len(cases), a.ranks))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
