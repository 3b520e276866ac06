// The operator's page in a real browser: headless Chromium from Debian, driven over
// its DevTools protocol by puppeteer-core (which downloads no browser), against
// stationd on a replayed operator-errors session (fastrack simulate -> fastrack vcan +
// fastrack replay -> stationd with [hmi]), with 10 pages connected.
// It asserts what an operator and a supervisor rely on: the due marker moves after each
// OK, a blocked attempt shows the bolt the tool is at and why, acknowledging clears the
// alarm, a wrong PIN is refused (and the right one lets a supervisor skip a bolt, which
// the journal records with who), a scanned part id reaches the journal, a foreign Origin
// and a wrong session token are refused, and the page reconnects by itself after a
// restart of stationd. The restarted stationd runs the station in image mode ([hmi]
// image, [[bolt]] image_xy: tests/hmi/part/thesis_testbed_plate.svg): its markers sit
// at their pixels on the picture, and the cycle it resumes from the journal still has
// the bolt a supervisor skipped before the restart skipped (with who, in its log). Screenshots of each step go to $HMI_ARTIFACTS. It
// prints the update rate every page saw (a figure, not an assertion).
//
// env: FASTRACK_BIN, STATIOND_BIN, HMI_WEB, HMI_ARTIFACTS, HMI_SCENARIO
"use strict";

const assert = require("node:assert/strict");
const { spawn, spawnSync } = require("node:child_process");
const fs = require("node:fs");
const net = require("node:net");
const os = require("node:os");
const path = require("node:path");
const puppeteer = require("puppeteer-core");
const WebSocket = require("ws");

const env = (name) => {
  const v = process.env[name];
  if (!v) throw new Error(`${name} is not set`);
  return v;
};
const FASTRACK = env("FASTRACK_BIN");
const STATIOND = env("STATIOND_BIN");
const WEB = env("HMI_WEB");
const ARTIFACTS = env("HMI_ARTIFACTS");
const SCENARIO = env("HMI_SCENARIO");
const PIN = "4711";
const PAGES = 10;
const PLATE = path.join(__dirname, "part", "thesis_testbed_plate.svg");
const PLATE_SIZE = [650, 320];
// The picture's pixel of a point on the plate (the formula in the SVG's comment).
const plateXy = (x, y) => [Math.round((x + 0.5) * 1000), Math.round((-0.18 - y) * 1000)];

const dir = fs.mkdtempSync(path.join(os.tmpdir(), "fastrack-hmi-"));
const children = [];
let failed = true;

function log(text) {
  process.stdout.write(`[${(process.uptime()).toFixed(1)} s] ${text}\n`);
}

function run(argv, name, options = {}) {
  const out = fs.openSync(path.join(dir, `${name}.out`), "a");
  const err = fs.openSync(path.join(dir, `${name}.err`), "a");
  const child = spawn(argv[0], argv.slice(1), { stdio: ["ignore", out, err], ...options });
  child.name = name;
  child.exited = new Promise((resolve) => child.on("exit", (code, signal) => resolve({ code, signal })));
  children.push(child);
  return child;
}

async function stop(child) {
  if (child.exitCode !== null || child.signalCode !== null) return child.exited;
  child.kill("SIGTERM");
  const timer = setTimeout(() => child.kill("SIGKILL"), 5000);
  const r = await child.exited;
  clearTimeout(timer);
  return r;
}

async function until(what, fn, ms = 20000) {
  const end = Date.now() + ms;
  for (;;) {
    const v = await fn();
    if (v) return v;
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 50));
  }
}

function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.listen(0, "127.0.0.1", () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
    s.on("error", reject);
  });
}

function sql(query) {
  const r = spawnSync("sqlite3", [path.join(dir, "journal.db"), query], { encoding: "utf8" });
  assert.equal(r.status, 0, r.stderr);
  return r.stdout.trim();
}

async function shot(page, name) {
  await page.screenshot({ path: path.join(ARTIFACTS, `${name}.png`) });
  log(`screenshot ${name}.png`);
}

// What the page shows, read from its DOM (text and data-* attributes, not pixels).
async function view(page) {
  return page.evaluate(() => {
    const due = [...document.querySelectorAll("#views .marker[data-due='true']")].map((m) => m.dataset.bolt);
    const markers = {};
    for (const m of document.querySelectorAll("#views .marker")) {
      markers[m.dataset.bolt] = { state: m.dataset.state, text: m.querySelector("text.state").textContent };
    }
    const blocked = document.getElementById("blocked");
    const alarm = document.getElementById("alarm");
    return {
      due, markers,
      dueText: document.getElementById("due-bolt").textContent,
      count: document.getElementById("cycle-count").textContent,
      list: [...document.querySelectorAll("#bolt-list li")].map((li) => li.textContent),
      blocked: blocked.hidden ? null : { bolt: blocked.dataset.bolt, text: document.getElementById("blocked-text").textContent },
      alarm: alarm.hidden ? null : document.getElementById("alarm-text").textContent,
      conn: document.getElementById("conn").textContent,
      login: document.getElementById("login-status").textContent,
      part: document.getElementById("part-id").textContent,
      result: document.getElementById("last-result").textContent,
      connects: window.hmi.stats.connects,
    };
  });
}

// Adds image_xy to every [[bolt]] of a station file as the config writer wrote it.
function withImageXy(text) {
  return text.split("[[bolt]]").map((block, i) => {
    if (i === 0) return block;
    const p = block.match(/\nposition = \[([-0-9.e]+), ([-0-9.e]+), [-0-9.e]+\]/);
    assert.ok(p, `a [[bolt]] without a position: ${block}`);
    const [u, v] = plateXy(Number(p[1]), Number(p[2]));
    return block.replace(/\n(id = "[^"]+")\n/, `\n$1\nimage_xy = [${u}, ${v}]\n`);
  }).join("[[bolt]]");
}

// Where each marker sits on the part picture, in the picture's pixels (from the screen
// boxes of the picture and of each marker's body).
async function imageMarkers(page) {
  return page.evaluate(([w, h]) => {
    const img = document.querySelector("#views svg image");
    if (!img) return null;
    const box = img.getBoundingClientRect();
    const out = {};
    for (const m of document.querySelectorAll("#views .marker")) {
      const b = m.querySelector("circle.body").getBoundingClientRect();
      out[m.dataset.bolt] = {
        xy: [(b.x + b.width / 2 - box.x) * w / box.width, (b.y + b.height / 2 - box.y) * h / box.height],
        state: m.dataset.state, text: m.querySelector("text.state").textContent,
        label: m.querySelector("text.label").textContent,
      };
    }
    return { href: img.getAttribute("href"), markers: out };
  }, PLATE_SIZE);
}

async function expectDue(page, bolt) {
  const v = await until(`due marker at ${bolt}`, async () => {
    const v = await view(page);
    return v.due.length === 1 && v.due[0] === bolt && v.dueText === bolt ? v : null;
  }, 40000);
  assert.ok(v.list.some((t) => t.startsWith(bolt) && t.includes("DUE")), `list shows ${bolt} due: ${v.list}`);
  return v;
}

function startStationd(station, port, toolPort, run_no) {
  return run([STATIOND, "--station", station, "--imu", path.join(dir, "imu"),
    "--can", `unix:${path.join(dir, "can.sock")}`, "--tool", `tcp://127.0.0.1:${toolPort}`,
    "--journal", path.join(dir, "journal.db"), "--no-sync", "--start-cycle",
    "--status-socket", path.join(dir, "stationd.sock"), "--hmi-web", WEB], `stationd${run_no}`);
}

async function main() {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  log(`working in ${dir}`);
  // The session, the supervisor's PIN hash and the station with [hmi].
  let r = spawnSync(FASTRACK, ["simulate", "--scenario", SCENARIO, "--seed", "1", "--out",
    path.join(dir, "session")], { encoding: "utf8" });
  assert.equal(r.status, 0, `simulate: ${r.stderr}`);
  r = spawnSync(FASTRACK, ["hash-pin", "--raw", "--iterations", "20000"], { input: `${PIN}\n`, encoding: "utf8" });
  assert.equal(r.status, 0, `hash-pin: ${r.stderr}`);
  const hash = r.stdout.trim();
  assert.match(hash, /^pbkdf2-sha256\$20000\$[0-9a-f]{32}\$[0-9a-f]{64}$/);
  const port = await freePort();
  const toolPort = await freePort();
  const station = path.join(dir, "station-hmi.toml");
  const sessionStation = fs.readFileSync(path.join(dir, "session", "station.toml"), "utf8");
  const hmiSection = `\n[hmi]\nlisten = "127.0.0.1:${port}"\nsupervisor_pin_hash = "${hash}"\n`;
  fs.writeFileSync(station, sessionStation + hmiSection);
  // The same station in image mode, for the restart: the plate's picture beside it.
  fs.copyFileSync(PLATE, path.join(dir, "plate.svg"));
  const imageStation = path.join(dir, "station-image.toml");
  fs.writeFileSync(imageStation, withImageXy(sessionStation) + hmiSection + `image = "plate.svg"\n`);

  // The browser first (it takes seconds on a loaded machine), then the stack, the way
  // tests/e2e starts it.
  const browser = await puppeteer.launch({
    executablePath: "/usr/bin/chromium",
    headless: true,
    userDataDir: path.join(dir, "chromium"),
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync",
      "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
      `--user-data-dir=${path.join(dir, "chromium")}`],
  });
  // The stack, the way tests/e2e starts it.
  run([FASTRACK, "vcan", "--quiet", path.join(dir, "can.sock")], "vcan");
  await until("the CAN socket", () => fs.existsSync(path.join(dir, "can.sock")));
  const replay = run([FASTRACK, "replay", path.join(dir, "session"), "--imu-link", path.join(dir, "imu"),
    "--can", `unix:${path.join(dir, "can.sock")}`, "--tool", `tcp://127.0.0.1:${toolPort}`,
    "--tool-log", path.join(dir, "tool.jsonl"), "--speed", "1", "--linger", "2"], "replay");
  await until("the IMU pty", () => fs.existsSync(path.join(dir, "imu")));
  let stationd = startStationd(station, port, toolPort, 1);
  await until("stationd's page", () => fs.existsSync(path.join(dir, "stationd1.out")) &&
    fs.readFileSync(path.join(dir, "stationd1.out"), "utf8").includes("hmi: serving"));
  // The status socket is for the daemon's user and group only.
  assert.equal(fs.statSync(path.join(dir, "stationd.sock")).mode & 0o777, 0o660);

  try {
    const url = `http://127.0.0.1:${port}/`;
    const page = await browser.newPage();
    const pageErrors = [];
    page.on("pageerror", (e) => { pageErrors.push(String(e)); log(`page error: ${e}`); });
    await page.setViewport({ width: 1600, height: 900 });
    await page.goto(url);
    // A supervisor's screen beside the line: on this loaded 2-core machine a Modbus
    // exchange can time out, a fault that latches until a supervisor resets it (as it
    // should). This one resets such a fault as a supervisor would, and says so.
    const supervisor = { resets: 0, last: 0 };
    supervisor.ws = new WebSocket(`ws://127.0.0.1:${port}/ws`, { origin: `http://127.0.0.1:${port}` });
    supervisor.ws.on("message", (data) => {
      const m = JSON.parse(data.toString());
      if (m.type === "hello") {
        supervisor.token = m.token;
        supervisor.ws.send(JSON.stringify({ type: "login", name: "line-lead", pin: PIN, token: m.token }));
      } else if (m.type === "state" && /tool link error|result missing/.test(m.faults) &&
        Date.now() - supervisor.last > 1000) {
        supervisor.last = Date.now();
        supervisor.resets += 1;
        log(`supervisor screen: reset (${m.faults})`);
        supervisor.ws.send(JSON.stringify({ type: "command", command: "reset", token: supervisor.token }));
      }
    });
    supervisor.ws.on("error", () => {});

    // The other 9 screens: WebSocket clients that speak to stationd as the page does (its
    // Origin, hello, layout, states) and count what they get. Nine more Chromium tabs
    // would load this 2-core machine more than the station itself, and the point is the
    // load on stationd.
    const watchers = [];
    for (let i = 1; i < PAGES; ++i) {
      const w = { states: 0, first: 0, last: 0, alarm: null };
      w.ws = new WebSocket(`ws://127.0.0.1:${port}/ws`, { origin: `http://127.0.0.1:${port}` });
      w.ws.on("message", (data) => {
        const m = JSON.parse(data.toString());
        if (m.type !== "state") return;
        const now = Number(process.hrtime.bigint()) / 1e6;
        w.states += 1;
        if (!w.first) w.first = now;
        w.last = now;
        w.alarm = m.alarm.kind;
      });
      w.ws.on("error", () => {});
      watchers.push(w);
    }

    // A scanner types the part id and Enter into the focused field.
    await until("the first state", () => page.evaluate(() => !!window.hmi.state));
    await page.focus("#part-input");
    await page.keyboard.type("PART-0042\n", { delay: 5 });
    await until("the part id", async () => (await view(page)).part === "PART-0042");

    // 1. B1 is due; after its OK the due marker moves to B4.
    let v = await expectDue(page, "B1");
    await shot(page, "01-b1-due");
    v = await expectDue(page, "B4");
    assert.equal(v.markers.B1.state, "ok");
    assert.equal(v.markers.B1.text, "OK");
    assert.match(v.result, /^B1 OK: .* N·m \(target /);
    await shot(page, "02-b1-ok-b4-due");

    // 2. The tool at B5 while B4 is due: blocked, B5 flashes, the reason in words.
    v = await until("the blocked banner", async () => {
      const v = await view(page);
      return v.blocked ? v : null;
    });
    assert.equal(v.blocked.bolt, "B5");
    assert.match(v.blocked.text, /Tool at B5: out of sequence\. Go to B4/);
    await until("B5 flashing", () => page.evaluate(() =>
      document.querySelector("#views .marker[data-bolt='B5']").classList.contains("blocked-flash")));
    await shot(page, "03-blocked-b5");

    // 3. Three NOKs at B4: the alarm; acknowledging clears it.
    v = await until("the NOK-limit alarm", async () => {
      const v = await view(page);
      return v.alarm ? v : null;
    }, 40000);
    assert.match(v.alarm, /NOK too many times at B4/);
    assert.equal(v.markers.B4.state, "nok");
    assert.match(v.markers.B4.text, /NOK ×3/);
    await shot(page, "04-alarm");
    // The operator's acknowledgement is not enough for the NOK limit (a quality decision);
    // the supervisor's screen acknowledges it.
    await page.click("#ack-button");
    await new Promise((r) => setTimeout(r, 500));
    assert.match((await view(page)).alarm || "", /NOK too many times at B4/,
      "an operator's ack cleared the NOK limit");
    supervisor.ws.send(JSON.stringify({ type: "command", command: "supervisor-ack", token: supervisor.token }));
    await until("the alarm cleared", async () => (await view(page)).alarm === null, 5000);
    for (const w of watchers) {
      await until("the alarm cleared on every screen", () => w.alarm === "none", 5000);
    }
    await shot(page, "05-acknowledged");

    // 4. B4 OK: due moves to B5; B1 again is blocked as already fastened; B5 OK: B6.
    v = await expectDue(page, "B5");
    assert.equal(v.markers.B4.state, "ok");
    v = await until("the second blocked attempt", async () => {
      const v = await view(page);
      return v.blocked && v.blocked.bolt === "B1" ? v : null;
    }, 30000);
    assert.match(v.blocked.text, /Tool at B1: already fastened\. Go to B5/);
    await shot(page, "06-blocked-b1-done");
    v = await expectDue(page, "B6");
    assert.equal(v.markers.B5.state, "ok");
    assert.equal(v.count, "4 of 5");
    await shot(page, "07-b5-ok-b6-due");

    // 5. Skip needs a supervisor; a wrong PIN is refused.
    assert.equal(await page.$eval("#skip-button", (b) => b.disabled), true);
    await page.type("#login-name", "Ana");
    await page.type("#login-pin", "0000");
    await page.click("#login-button");
    await until("the wrong PIN refused", async () => /wrong PIN/.test((await view(page)).login), 5000);
    assert.equal(await page.$eval("#skip-button", (b) => b.disabled), true);
    await shot(page, "08-wrong-pin");
    // A page cannot skip by sending the command anyway: the server checks the role.
    const refusedSkip = await page.evaluate(() => new Promise((resolve) => {
      const ws = window.hmi.ws;
      const on = (e) => {
        const m = JSON.parse(e.data);
        if (m.type === "reply" && m.command === "skip") { ws.removeEventListener("message", on); resolve(m); }
      };
      ws.addEventListener("message", on);
      ws.send(JSON.stringify({ type: "command", command: "skip", token: window.hmi.token }));
    }));
    assert.equal(refusedSkip.ok, false);
    assert.match(refusedSkip.error, /needs a supervisor/);
    await new Promise((r) => setTimeout(r, 1200)); // the wrong-PIN spacing (1 s)
    await page.type("#login-pin", PIN);
    await page.click("#login-button");
    await until("the supervisor session", async () => (await view(page)).login === "supervisor: Ana", 5000);
    await page.click("#skip-button");
    v = await expectDue(page, "B7");
    assert.equal(v.markers.B6.state, "skipped");
    await shot(page, "09-b6-skipped");

    // 6. Update rate seen by each of the 10 pages so far (a figure for the report).
    const rates = [];
    const own = await page.evaluate(() => window.hmi.stats);
    for (const s of [own, ...watchers]) {
      rates.push((s.states - 1) / ((s.last - s.first) / 1000));
    }
    for (const w of watchers) w.ws.close();
    supervisor.ws.close();
    log(`supervisor screen: ${supervisor.resets} fault reset(s)`);
    rates.sort((a, b) => a - b);
    log(`page update rate with ${PAGES} pages: min ${rates[0].toFixed(1)} Hz, median ` +
      `${rates[Math.floor(rates.length / 2)].toFixed(1)} Hz, max ${rates[rates.length - 1].toFixed(1)} Hz`);

    // 7. Teach-in from the page (supervisor): the tool rests in the air during the idle, so
    // a still window is recorded for the first bolt to teach; saving writes a new file.
    // Teaching ends the cycle (the tool stays off).
    await page.click("#teach-start");
    await until("a taught bolt", () => page.evaluate(() =>
      document.querySelectorAll("#teach-list li").length > 0), 15000);
    assert.equal(await page.$eval("#teach-list li", (li) => li.dataset.bolt), "B1");
    assert.match(await page.$eval("#teach-list li", (li) => li.textContent), /^B1: .* mm ±\d/);
    // Re-teach B1 from the page: the next still window replaces it (still one B1).
    const teachStatus = () => page.$eval("#teach-status", (e) => e.textContent);
    await page.type("#teach-bolt-id", "B1");
    await page.click("#teach-bolt");
    await until("the re-teach asked for", async () =>
      /put the tip on B1 .*re-teach: put the tip on B1/.test(await teachStatus()), 5000);
    await until("B1 taught again", async () => {
      const t = await teachStatus();
      return !/re-teach:/.test(t) && /· B1: \(.* mm, spread .*tilt/.test(t);
    }, 15000);
    assert.deepEqual(await page.$$eval("#teach-list li", (lis) => lis.map((li) => li.dataset.bolt)), ["B1"]);
    await page.click("#teach-save");
    await until("the saved file", async () =>
      /saved 1 bolt\(s\) to .*station-hmi\.taught\.toml/.test(
        await page.$eval("#teach-status", (e) => e.textContent)), 5000);
    assert.ok(fs.existsSync(path.join(dir, "station-hmi.taught.toml")));
    await shot(page, "10-teach-in");
    await page.click("#teach-stop");

    // A new cycle from the page, and the supervisor skips its first bolt.
    await page.click("#start-button");
    await expectDue(page, "B1");
    await page.click("#skip-button");
    v = await expectDue(page, "B4");
    assert.equal(v.markers.B1.state, "skipped");

    // 8. stationd restarts mid-cycle, now with the part picture: the page says so and
    // reconnects by itself, draws the picture with every marker at its image_xy, and the
    // resumed cycle (from the journal) still has B1 skipped and B4 due.
    const exit = await stop(stationd);
    assert.equal(exit.code, 0);
    await until("the page noticing", async () => /reconnecting/.test((await view(page)).conn), 10000);
    await shot(page, "11-stationd-down");
    stationd = startStationd(imageStation, port, toolPort, 2);
    await until("the page reconnected", async () => {
      const v = await view(page);
      return v.conn === "connected" && v.connects >= 2;
    }, 30000);
    await until("a state from the new stationd", () => page.evaluate(() => window.hmi.state.uptime_s < 30 && window.hmi.state.seq > 2), 10000);
    const pictured = await until("the part picture", () => imageMarkers(page), 10000);
    assert.equal(pictured.href, "/part-image");
    assert.equal(await page.evaluate(() => document.querySelectorAll("#views .view").length), 1,
      "image mode: the picture instead of the top and side views");
    const expected = { B1: "SKIPPED", B4: "DUE" };
    v = await expectDue(page, "B4");
    const markers = (await imageMarkers(page)).markers;
    for (const b of ["B1", "B2", "B3", "B4", "B5", "B6", "B7", "B8"]) {
      const m = markers[b];
      assert.ok(m, `a marker for ${b} on the picture`);
      assert.equal(m.label, b);
      const line = sessionStation.split("[[bolt]]").find((t) => t.includes(`id = "${b}"`));
      const p = line.match(/\nposition = \[([-0-9.e]+), ([-0-9.e]+),/);
      const want = plateXy(Number(p[1]), Number(p[2]));
      assert.ok(Math.hypot(m.xy[0] - want[0], m.xy[1] - want[1]) < 1.5,
        `${b} at (${m.xy.map((c) => c.toFixed(1))}) px on the picture, its image_xy is (${want})`);
      assert.equal(m.text, expected[b] || "", `${b} says ${expected[b] || "nothing (pending)"}`);
    }
    assert.equal(v.markers.B1.state, "skipped");
    assert.match(fs.readFileSync(path.join(dir, "stationd2.out"), "utf8"),
      /still skipped: .*B1 .*left unfastened \(by Ana\)/);
    await shot(page, "12-restarted-image-mode");

    // 9. The WebSocket refuses a foreign Origin and a command without the page's token.
    const foreign = await new Promise((resolve) => {
      const ws = new WebSocket(`ws://127.0.0.1:${port}/ws`, { origin: "http://evil.example" });
      ws.on("unexpected-response", (_req, res) => resolve(res.statusCode));
      ws.on("open", () => { ws.close(); resolve("opened"); });
      ws.on("error", () => resolve("error"));
    });
    assert.equal(foreign, 403);
    const tokenReply = await new Promise((resolve, reject) => {
      const ws = new WebSocket(`ws://127.0.0.1:${port}/ws`, { origin: `http://127.0.0.1:${port}` });
      ws.on("message", (data) => {
        const m = JSON.parse(data.toString());
        if (m.type === "hello") ws.send(JSON.stringify({ type: "command", command: "ack", token: "not-the-token" }));
        if (m.type === "reply") { ws.close(); resolve(m); }
      });
      ws.on("error", reject);
    });
    assert.equal(tokenReply.ok, false);
    assert.match(tokenReply.error, /session token/);

    // The journal: the part id on the cycle, the skip with who.
    assert.ok(sql("SELECT part_id FROM cycles").split("\n").includes("PART-0042"));
    const skip = sql("SELECT message FROM events WHERE kind = 'BoltSkipped'");
    assert.match(skip, /B6 .*left unfastened \(by Ana\)/);
    assert.deepEqual(pageErrors, []);
    failed = false;
    log("all assertions held");
  } finally {
    await browser.close();
  }
  await stop(replay);
}

main()
  .catch((e) => {
    console.error(e);
  })
  .finally(async () => {
    for (const c of children.reverse()) await stop(c);
    if (failed) {
      for (const f of fs.readdirSync(dir).filter((f) => /\.(out|err)$/.test(f))) {
        const text = fs.readFileSync(path.join(dir, f), "utf8");
        console.error(`---- ${f} (tail)\n${text.split("\n").slice(-25).join("\n")}`);
      }
    }
    if (failed) {
      console.error(`---- kept ${dir}`);
    } else {
      fs.rmSync(dir, { recursive: true, force: true });
    }
    process.exit(failed ? 1 : 0);
  });
