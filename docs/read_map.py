#!/usr/bin/env python3
"""Read an absrp propulsion map (docs/map-format.md) with numpy: python3 read_map.py FILE."""
import json, struct, sys, zlib
import numpy as np

def read_map(path):
    b = open(path, "rb").read()
    assert b[:8] == b"ABSRPMAP", "not an absrp map"
    version, hlen = struct.unpack_from("<II", b, 8)
    assert version == 1, f"format version {version}"
    header_bytes = b[16:16 + hlen]
    (plen,) = struct.unpack_from("<Q", b, 16 + hlen)
    payload = b[24 + hlen:24 + hlen + plen]
    (crc,) = struct.unpack_from("<I", b, 24 + hlen + plen)
    assert crc == zlib.crc32(header_bytes + payload), "checksum mismatch"
    header, data = json.loads(header_bytes), np.frombuffer(payload, "<f8")
    arrays = {a["name"]: data[a["offset"]:a["offset"] + int(np.prod(a["shape"]))].reshape(a["shape"])
              for a in header["arrays"]}
    return header, arrays

if __name__ == "__main__":
    header, arrays = read_map(sys.argv[1])
    print(f"O/F {header['of_ratio']} model {header['model']}, arrays {list(arrays)}")
    print(f"isp_s[0,0] = {float(arrays['isp_s'][0, 0])!r}")
