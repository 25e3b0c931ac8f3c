#!/usr/bin/env python3
"""Count the complete sample records (channel MDQ_SAMPLE) of an LCM event log (mdqd's
journal) and print the count; the session record at a journal's head is not a sample.
A record: sync 0xEDA1DA01, int64 event number, int64 utime, int32 channel length, int32 data
length, channel, data (big-endian). A record cut by the end of the file is not counted.
  usage: journal_records.py FILE"""
import struct
import sys

data = open(sys.argv[1], "rb").read()
pos, n = 0, 0
while pos + 28 <= len(data):
    sync, _num, _ts, cl, dl = struct.unpack(">IqqII", data[pos:pos + 28])
    if sync != 0xEDA1DA01:
        sys.exit("journal_records: no sync word at %d" % pos)
    end = pos + 28 + cl + dl
    if end > len(data):
        break
    n += data[pos + 28:pos + 28 + cl] == b"MDQ_SAMPLE"
    pos = end
print(n)
