import { McapIndexedReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { open } from "fs/promises";
const [file, topic, from, to] = process.argv.slice(2);
const h = await open(file, "r");
const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(h) });
const topics = new Set([...reader.channelsById.values()].filter(c => c.topic.startsWith(topic)).map(c => c.id));
const t0 = 0n;
for await (const m of reader.readMessages({ topics: undefined })) { const ts=Number(m.logTime)/1e9; if (ts < Number(from) || ts > Number(to)) continue;
  if (!topics.has(m.channelId)) continue;
  const ch = reader.channelsById.get(m.channelId);
  console.log(ch.topic, ((Number(m.logTime - t0))/1e9).toFixed(3), new TextDecoder().decode(m.data).slice(0, 600));
}
await h.close();
