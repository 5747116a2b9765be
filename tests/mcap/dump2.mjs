import { McapIndexedReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { open } from "fs/promises";
const [file, topic, from, to] = process.argv.slice(2);
const h = await open(file, "r");
const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(h) });
let first = null, n = 0;
for await (const m of reader.readMessages({ topics: [topic] })) {
  if (first === null) { first = m.logTime; console.log("first", m.logTime); }
  const ts = Number(m.logTime) / 1e9;
  if (ts < Number(from) || ts > Number(to)) continue;
  console.log(ts.toFixed(3), new TextDecoder().decode(m.data).slice(0, 700));
  if (++n > 40) break;
}
await h.close();
