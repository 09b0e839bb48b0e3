#!/usr/bin/env python3
"""Bad Modbus TCP clients against `pneudrive plant` for SECONDS (bench/plant_rt.sh): 5 idle
connections, 5 that send half a frame and stall, and a flood that sends random bytes, frames
with wrong lengths and illegal functions as fast as the plant takes them, reconnecting when it
is closed. Prints how many sends and reconnects it made.
usage: hostile_clients.py PORT SECONDS"""
import os
import random
import socket
import sys
import time

port, secs = int(sys.argv[1]), float(sys.argv[2])
rng = random.Random(14)


def dial():
    s = socket.create_connection(("127.0.0.1", port))
    s.setblocking(False)
    return s


idle = [dial() for _ in range(5)]
half = [dial() for _ in range(5)]
for h in half:
    h.send(bytes([0, 1, 0, 0, 0, 6, 1, 4]))  # a header and one byte of a 5-byte PDU
flood, sends, reconnects = dial(), 0, 0
end = time.monotonic() + secs
while time.monotonic() < end:
    kind = rng.randrange(3)
    if kind == 0:
        msg = os.urandom(rng.randrange(1, 300))
    elif kind == 1:  # an illegal function, answered with exception 1
        msg = bytes([0, 2, 0, 0, 0, 2, 1, rng.choice([7, 8, 0x11, 0x2B, 0x41])])
    else:  # a read of 200 registers: exception 3
        msg = bytes([0, 3, 0, 0, 0, 6, 1, 4, 0, 0, 0, 200])
    try:
        flood.send(msg)
        sends += 1
        try:
            while flood.recv(4096):
                pass
        except BlockingIOError:
            pass
    except (BlockingIOError, ConnectionError, OSError):
        flood.close()
        flood = dial()
        reconnects += 1
    time.sleep(0.0005)
print(f"hostile clients: 5 idle, 5 half-sent, a flood of {sends} sends, {reconnects} reconnects")
