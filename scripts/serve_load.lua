-- wrk's body script for scripts/serve_load.sh: POSTs classify bodies and checks each answer.
--
--   wrk ... -s scripts/serve_load.lua URL -- GOOD EXPECTED BAD_EVERY QUOTA DONE_PREFIX
--
-- GOOD: a file of classify bodies, one a line; body k holds k pairs, so that an answer names
-- its request by its number of results. EXPECTED: for each body, a line of its probabilities
-- (every result's, in order, space-separated), from a reference request. BAD_EVERY: every
-- BAD_EVERY-th request of a thread is a malformed body (0: none). QUOTA: a thread stops after
-- that many answers and creates DONE_PREFIX<thread> (0: run for wrk's -d). An answer is
-- correct when it is a 200 whose probabilities match a good body's within 1e-4 (batching may
-- change the last float digits), or a 400 with an "error" for a malformed body; any other
-- answer is counted in other (503 and 504 also apart). done() prints
-- one JSON line: counts, wrk's socket errors, latency percentiles in microseconds.

local threads = {}
local counter = 0

function setup(thread)
  counter = counter + 1
  thread:set("id", counter)
  table.insert(threads, thread)
end

local malformed = {
  '{"pairs": [{"premise": "the robot moved to the pot"}]}',
  '{"pairs": [{"premise": 7, "hypothesis": "x"}]}',
  '{"pairs": "the robot"}',
  '{"pairs": [{"premise": "a", "hypothesis": "b"}], "unknown": 1}',
  '{"pairs": [{"premise": "a", "hypothesis": ',
  'not json at all',
  '[]',
}

local function numbers(text)
  local out = {}
  for v in text:gmatch("[-+]?[%d%.]+[eE]?[-+]?%d*") do out[#out + 1] = tonumber(v) end
  return out
end

function init(args)
  good, expected = {}, {}
  for line in io.lines(args[1]) do good[#good + 1] = line end
  for line in io.lines(args[2]) do
    local v = numbers(line)
    expected[#v] = v
  end
  bad_every = tonumber(args[3]) or 0
  quota = tonumber(args[4]) or 0
  done_prefix = args[5] or ""
  n, sent_good, sent_bad = 0, 0, 0
  answered, ok, bad_400, wrong, other = 0, 0, 0, 0, 0
  status_503, status_504 = 0, 0  -- of other: the queue was full, the deadline passed
  wrk.method = "POST"
  wrk.headers["Content-Type"] = "application/json"
end

function request()
  n = n + 1
  if bad_every > 0 and n % bad_every == 0 then
    sent_bad = sent_bad + 1
    return wrk.format(nil, nil, nil, malformed[(n / bad_every) % #malformed + 1])
  end
  sent_good = sent_good + 1
  return wrk.format(nil, nil, nil, good[n % #good + 1])
end

-- Whether a 200's probabilities are a good body's.
local function correct(body)
  local probs = {}
  for group in body:gmatch('"probs":{([^}]*)}') do
    for _, v in ipairs(numbers(group:gsub('"[^"]*":', " "))) do probs[#probs + 1] = v end
  end
  local want = expected[#probs]
  if want == nil or #probs == 0 then return false end
  for i = 1, #probs do
    if math.abs(probs[i] - want[i]) > 1e-4 then return false end
  end
  return true
end

function response(status, headers, body)
  if quota > 0 and answered >= quota then return end  -- after the stop
  answered = answered + 1
  if status == 200 then
    if correct(body) then ok = ok + 1 else wrong = wrong + 1 end
  elseif status == 400 and body:find('"error"', 1, true) then
    bad_400 = bad_400 + 1
  else
    other = other + 1
    if status == 503 then status_503 = status_503 + 1 end
    if status == 504 then status_504 = status_504 + 1 end
  end
  if quota > 0 and answered == quota then
    local f = io.open(done_prefix .. wrk.thread:get("id"), "w")
    if f then f:close() end
    wrk.thread:stop()
  end
end

function done(summary, latency, requests)
  local t = {sent_good = 0, sent_bad = 0, answered = 0, ok = 0, bad_400 = 0, wrong = 0, other = 0,
             status_503 = 0, status_504 = 0}
  for _, thread in ipairs(threads) do
    for k, _ in pairs(t) do t[k] = t[k] + (thread:get(k) or 0) end
  end
  local e = summary.errors
  io.write(string.format(
      '{"requests": %d, "seconds": %.3f, "rps": %.1f, "sent_good": %d, "sent_bad": %d, ' ..
      '"answered": %d, "ok": %d, "bad_400": %d, "wrong": %d, "other": %d, "status_503": %d, ' ..
      '"status_504": %d, ' ..
      '"connect_errors": %d, "read_errors": %d, "write_errors": %d, "timeouts": %d, ' ..
      '"p50_us": %d, "p95_us": %d, "p99_us": %d, "max_us": %d}\n',
      summary.requests, summary.duration / 1e6, summary.requests / (summary.duration / 1e6),
      t.sent_good, t.sent_bad, t.answered, t.ok, t.bad_400, t.wrong, t.other, t.status_503,
      t.status_504,
      e.connect, e.read, e.write, e.timeout,
      latency:percentile(50), latency:percentile(95), latency:percentile(99), latency.max))
end
