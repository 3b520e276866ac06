#!/usr/bin/python3
"""An independent Modbus TCP peer for the toolctl tests: a pymodbus 3.0.0 server with plain
data blocks (0-based addresses, zero_mode=True) that records every write a client makes.

Usage: modbus_peer.py PORT
Control lines on stdin, one reply line (JSON) each on stdout:
  set TABLE ADDR V [V ...]   TABLE one of co, di, hr, ir; answered {"ok": true}
  dump                       {"co": [...], "di": [...], "hr": [...], "ir": [...],
                              "writes": [["co", 0, [1]], ...]}  (first 64 of each table)
"ready PORT" is printed once the server accepts connections.
"""
import asyncio
import json
import sys

from pymodbus.datastore import (ModbusSequentialDataBlock, ModbusServerContext,
                                ModbusSlaveContext)
from pymodbus.server import StartAsyncTcpServer

SIZE = 256
DUMP = 64
writes = []


class RecordingBlock(ModbusSequentialDataBlock):
    """Records the writes that arrive over Modbus; the test's own `set` bypasses it."""

    def __init__(self, table):
        super().__init__(0, [0] * SIZE)
        self.table = table

    def setValues(self, address, values):  # pylint: disable=invalid-name
        values = values if isinstance(values, list) else [values]
        writes.append([self.table, address, [int(v) for v in values]])
        super().setValues(address, values)


async def main(port):
    blocks = {name: RecordingBlock(name) for name in ("co", "di", "hr", "ir")}
    slave = ModbusSlaveContext(co=blocks["co"], di=blocks["di"], hr=blocks["hr"],
                               ir=blocks["ir"], zero_mode=True)
    context = ModbusServerContext(slaves=slave, single=True)
    server = await StartAsyncTcpServer(context=context, address=("127.0.0.1", port),
                                       allow_reuse_address=True, defer_start=True)
    serving = asyncio.ensure_future(server.serve_forever())
    await server.serving
    print(f"ready {port}", flush=True)

    loop = asyncio.get_running_loop()
    reader = asyncio.StreamReader()
    await loop.connect_read_pipe(lambda: asyncio.StreamReaderProtocol(reader), sys.stdin)
    while True:
        line = await reader.readline()
        if not line:
            break
        words = line.decode().split()
        if not words:
            continue
        if words[0] == "set" and len(words) >= 4 and words[1] in blocks:
            values = [int(w) for w in words[3:]]
            ModbusSequentialDataBlock.setValues(blocks[words[1]], int(words[2]), values)
            print(json.dumps({"ok": True}), flush=True)
        elif words[0] == "dump":
            dump = {name: [int(v) for v in block.values[:DUMP]] for name, block in blocks.items()}
            dump["writes"] = writes
            print(json.dumps(dump), flush=True)
        else:
            print(json.dumps({"error": line.decode().strip()}), flush=True)
    await server.shutdown()
    serving.cancel()


if __name__ == "__main__":
    asyncio.run(main(int(sys.argv[1])))
