#!/usr/bin/env python3
"""Writes the seed corpora of the protocol fuzz targets (tests/fuzz/fuzz_protocol.cpp) from the
protocol's test vectors (tests/protocol/vectors.txt). Run again after the vectors change:
    tests/fuzz/tools/make_protocol_seeds.py
"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")


def cobs_decode(data):
    out, i = bytearray(), 0
    while i < len(data):
        code = data[i]
        out += data[i + 1:i + code]
        i += code
        if code < 0xFF and i < len(data):
            out.append(0)
    return bytes(out)


def vectors():
    msgs = {}
    with open(os.path.join(ROOT, "tests", "protocol", "vectors.txt")) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 4 and parts[0] == "msg":
                wire = bytes.fromhex(parts[3])
                body = cobs_decode(wire.strip(b"\0"))
                msgs[parts[1]] = (wire, body[0], struct.unpack("<H", body[2:4])[0], body[4:-4])
    return msgs


def write(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def main():
    m = vectors()
    requests = [k for k in m if m[k][1] < 0x80]
    replies = [k for k in m if m[k][1] >= 0x80]

    # link_frames: split seed, then a byte stream
    write("link_frames", "requests", b"\x07" + b"".join(m[k][0] for k in requests))
    write("link_frames", "replies", b"\x2a" + b"".join(m[k][0] for k in replies))
    write("link_frames", "garbage-between", b"\x03" + m["hello"][0] + b"\x11\x22\x00\x00\x05\x33" +
          m["get_info"][0][:9] + m["info"][0])

    # device_requests: mode | (kind | id u16 | len u16 | type-1 | payload)...
    def chunk(name, kind=0):
        _, t, rid, payload = m[name]
        b = bytes([t - 1]) + payload
        return bytes([kind]) + struct.pack("<HH", rid, len(b)) + b
    write("device_requests", "every-request", b"\x00" + b"".join(chunk(k) for k in requests if k != "hello"))
    write("device_requests", "recording", b"\x01" + chunk("get_info") + chunk("record_start") + chunk("subscribe") +
          b"\x07" + struct.pack("<HH", 5, 0) + chunk("get_info"))
    write("device_requests", "no-hello", b"\x08" + chunk("get_info") + chunk("hello") + chunk("list_takes"))
    raw = m["delete_take"][0]
    write("device_requests", "raw-and-repeat", b"\x00" + b"\x06" + struct.pack("<HH", 0, len(raw)) + raw +
          chunk("delete_take") + chunk("delete_take") + chunk("list_takes"))

    # host_responses: first op | (selector | len u16 | payload) per request the client writes
    def answer(name, sel=0):
        payload = m[name][3]
        return bytes([sel]) + struct.pack("<H", len(payload)) + payload
    ops = ["info", "take_list", "take_meta", "series_speed", "series_marker", "series_timing", "file_data",
           "deleted", "config", "config_set_reply", "record_reply", "subscribed"]
    write("host_responses", "every-call", b"\x00" + answer("hello_reply") + b"".join(answer(k) for k in ops))
    write("host_responses", "pull", b"\x1c" + answer("hello_reply") + answer("take_list") + answer("take_meta") +
          answer("file_data") + answer("file_data") + answer("error"))
    write("host_responses", "errors-and-repeats", b"\x01" + answer("hello_reply", 16) + answer("error", 1) +
          answer("take_list", 3) + answer("take_meta", 4) + answer("take_meta"))


if __name__ == "__main__":
    main()
