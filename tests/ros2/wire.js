#!/usr/bin/env node
// The independent side of the ROS 2 wire tests (docs/ros2.md, "What was verified"): ROS 2
// CDR is encoded and decoded here by Foxglove's @foxglove/rosmsg2-serialization, with the
// message definitions of @foxglove/rosmsg-msgs-common (ROS 2 Humble's standard messages),
// this repository's tlqr_msgs .msg/.srv files (parsed by @foxglove/rosmsg) and
// rmw_dds_common's graph messages (written below from rmw_dds_common's .msg files, Jazzy).
//
//   node wire.js encode TYPE IN.json OUT.bin [GUID SEQ]   a message; with GUID and SEQ
//       (decimal) the rmw_cyclonedds_cpp request header goes between the 4-byte CDR
//       encapsulation header and the message: GUID as a uint64, SEQ as an int64.
//   node wire.js decode TYPE IN.bin [--service]           prints the message as JSON; with
//       --service IN.bin starts with the request header, printed as "request_header";
//       with --humble rmw_dds_common's Gid is Humble's (24 octets).
// TYPE: pkg/msg/Name or pkg/srv/Name_Request / pkg/srv/Name_Response.
"use strict";
const fs = require("fs");
const path = require("path");
const { parse, stringify } = require("@foxglove/rosmsg");
const { MessageReader, MessageWriter } = require("@foxglove/rosmsg2-serialization");
const common = require("@foxglove/rosmsg-msgs-common").ros2humble;

const kTlqrMsgs = path.join(__dirname, "..", "..", "ros2", "tlqr_msgs");
const kSeparator = "\n================================================================================\n";

// rmw_dds_common/msg (Jazzy: Gid is 16 octets; Humble's was 24).
const kRmwDdsCommon = {
  "rmw_dds_common/Gid": "uint8[16] data\n",
  "rmw_dds_common/NodeEntitiesInfo":
    "string<=256 node_namespace\nstring<=256 node_name\nGid[] reader_gid_seq\nGid[] writer_gid_seq\n",
  "rmw_dds_common/ParticipantEntitiesInfo": "Gid gid\nNodeEntitiesInfo[] node_entities_info_seq\n",
};

// Every .msg text we own, by "pkg/Name"; a service's parts as "pkg/Name_Request" / "_Response".
function ownTexts() {
  const texts = { ...kRmwDdsCommon };
  if (humble) texts["rmw_dds_common/Gid"] = "uint8[24] data\n";  // Humble's Gid.msg: char[24] data
  for (const f of fs.readdirSync(path.join(kTlqrMsgs, "msg"))) {
    texts["tlqr_msgs/" + path.basename(f, ".msg")] = fs.readFileSync(path.join(kTlqrMsgs, "msg", f), "utf8");
  }
  for (const f of fs.readdirSync(path.join(kTlqrMsgs, "srv"))) {
    const [request, response] = fs.readFileSync(path.join(kTlqrMsgs, "srv", f), "utf8").split(/^---$/m);
    const name = "tlqr_msgs/" + path.basename(f, ".srv");
    texts[name + "_Request"] = request;
    texts[name + "_Response"] = response;
  }
  return texts;
}

function definitions(type) {
  const short = type.replace("/msg/", "/").replace("/srv/", "/");
  const texts = ownTexts();
  let root;
  if (texts[short] !== undefined) {
    let text = texts[short];
    const pkg = short.split("/")[0];
    for (const [name, t] of Object.entries(texts)) {
      if (name !== short && !name.endsWith("_Request") && !name.endsWith("_Response")) {
        text += kSeparator + "MSG: " + name + "\n" + t;
      }
    }
    void pkg;
    // The standard messages our types use, as text, so that the parser resolves them.
    for (const name of ["std_msgs/Header"]) {
      text += kSeparator + "MSG: " + name + "\n" + stringify([{ definitions: common[name].definitions }]);
    }
    root = parse(text, { ros2: true }).filter((d) => d.name !== "std_msgs/Header");
  } else if (common[short] !== undefined) {
    root = [{ ...common[short], name: undefined }];
  } else {
    throw new Error("unknown type " + type);
  }
  return [...root, ...Object.values(common)];
}

function defaults(defs, def, value) {
  const out = value === undefined || value === null ? {} : { ...value };
  for (const f of def.definitions) {
    if (f.isConstant) continue;
    const sub = () => defs.find((d) => d.name === f.type);
    const one = (v) => {
      if (f.isComplex) return defaults(defs, sub(), v);
      if (v !== undefined) {
        if (f.type === "int64" || f.type === "uint64") return BigInt(v);
        return v;
      }
      if (f.type === "string") return "";
      if (f.type === "bool") return false;
      if (f.type === "time" || f.type === "duration") return { sec: 0, nanosec: 0 };
      if (f.type === "int64" || f.type === "uint64") return 0n;
      return 0;
    };
    if (f.isArray) {
      const v = out[f.name] ?? (f.arrayLength ? new Array(f.arrayLength).fill(undefined) : []);
      out[f.name] = Array.from(v, one);
    } else {
      out[f.name] = one(out[f.name]);
    }
  }
  return out;
}

function toJson(value) {
  return JSON.stringify(
    value,
    (_, v) => {
      if (typeof v === "bigint") return v.toString();
      if (ArrayBuffer.isView(v)) return Array.from(v, (x) => (typeof x === "bigint" ? x.toString() : x));
      return v;
    },
    1,
  );
}

let humble = false;

function main(argv) {
  const [command, type, input, ...rest] = argv;
  humble = rest.includes("--humble");
  const defs = definitions(type);
  if (command === "encode") {
    const [output, guid, seq] = rest;
    const message = defaults(defs, defs[0], JSON.parse(fs.readFileSync(input, "utf8")));
    let bytes = new MessageWriter(defs).writeMessage(message);
    if (guid !== undefined) {
      const header = Buffer.alloc(16);
      header.writeBigUInt64LE(BigInt(guid), 0);
      header.writeBigInt64LE(BigInt(seq), 8);
      bytes = Buffer.concat([Buffer.from(bytes.subarray(0, 4)), header, Buffer.from(bytes.subarray(4))]);
    }
    fs.writeFileSync(output, bytes);
    return 0;
  }
  if (command === "decode") {
    let bytes = fs.readFileSync(input);
    const out = {};
    if (rest.includes("--service")) {
      if (bytes.length < 20) throw new Error(input + ": " + bytes.length + " bytes, shorter than the request header");
      out.request_header = { guid: bytes.readBigUInt64LE(4).toString(), seq: bytes.readBigInt64LE(12).toString() };
      bytes = Buffer.concat([bytes.subarray(0, 4), bytes.subarray(20)]);
    }
    out.encapsulation = Array.from(bytes.subarray(0, 4));
    out.message = new MessageReader(defs).readMessage(bytes);
    process.stdout.write(toJson(out) + "\n");
    return 0;
  }
  throw new Error("usage: wire.js encode|decode TYPE IN [OUT [GUID SEQ]] [--service]");
}

try {
  process.exitCode = main(process.argv.slice(2));
} catch (e) {
  process.stderr.write("wire.js: " + e.message + "\n");
  process.exitCode = 1;
}
