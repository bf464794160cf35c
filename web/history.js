// The event log's page: filters → /history/events.json, a table, the same filters as a CSV link.
const el = (id) => document.getElementById(id);
const status = el('history-status');
// In LAN mode the log is for the operator (its link's token, passed in this page's fragment)
// and paired browsers (their pairing token).
const token = new URLSearchParams(location.hash.slice(1)).get('token') || localStorage.getItem('pawlink.pairing');
const auth = token ? { headers: { Authorization: `Bearer ${token}` } } : {};

function params() {
  const p = new URLSearchParams();
  const add = (key, value) => { if (value !== '' && value !== null && value !== undefined) p.set(key, value); };
  add('session', el('f-session').value);
  add('category', el('f-category').value);
  add('kind', el('f-kind').value.trim());
  add('client', el('f-client').value);
  add('limit', el('f-limit').value);
  return p;
}

function cell(text) {
  const td = document.createElement('td');
  td.textContent = text ?? '';
  return td;
}

async function loadSessions() {
  const response = await fetch('/history/sessions.json', auth);
  if (!response.ok) { status.textContent = await response.text(); return false; }
  const { current, sessions } = await response.json();
  const select = el('f-session');
  for (const s of sessions) {
    const option = document.createElement('option');
    option.value = String(s.id);
    option.textContent = `#${s.id} ${new Date(s.started_ms).toLocaleString()} (${s.robot}, ${s.rows} rows)${s.id === current ? ' — this run' : ''}`;
    select.append(option);
  }
  select.value = String(current);
  return true;
}

/** Save `url` as `name`, fetched with the token in a header: a token never goes in an address
 * (addresses end up in logs, proxies and the browser's history). */
async function download(url, name) {
  const response = await fetch(url, auth);
  if (!response.ok) { status.textContent = `Cannot download ${name}: ${await response.text()}`; return; }
  const href = URL.createObjectURL(await response.blob());
  const a = Object.assign(document.createElement('a'), { href, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(href), 60000);
}

/** A link that downloads `name`: a plain link without a token, else through `download`. */
function downloadOnClick(link, name) {
  link.addEventListener('click', (e) => {
    if (!token) return;
    e.preventDefault();
    download(link.href, name);
  });
}
downloadOnClick(el('csv'), 'pawlink-events.csv');

async function refresh() {
  const p = params();
  el('csv').href = `/history/events.csv?${new URLSearchParams(p)}`;
  const response = await fetch(`/history/events.json?${p}`, auth);
  if (!response.ok) { status.textContent = `Cannot read the log: ${await response.text()}`; return; }
  const { rows } = await response.json();
  const body = el('history').tBodies[0];
  body.replaceChildren(...rows.map((r) => {
    const tr = document.createElement('tr');
    tr.dataset.category = r.category;
    const source = r.source === 'gesture' ? `gesture ${r.gesture ?? ''}${r.latency_ms != null ? ` (${r.latency_ms.toFixed(0)} ms)` : ''}` : r.source;
    tr.append(cell(new Date(r.at_ms).toLocaleTimeString()), cell(r.robot_t != null ? r.robot_t.toFixed(2) : ''), cell(r.category),
      cell(r.kind), cell(r.client != null ? `${r.client}${r.role ? ` ${r.role}` : ''}` : ''), cell(source), cell(r.status), cell(r.detail));
    return tr;
  }));
  status.textContent = `${rows.length} rows, newest first.`;
}

async function loadRecordings() {
  const list = el('recordings');
  const response = await fetch('/history/recordings.json', auth);
  if (!response.ok) {
    list.replaceChildren(Object.assign(document.createElement('li'), { textContent: await response.text() }));
    return;
  }
  const { recordings } = await response.json();
  // The replay page fetches the recording itself: the token goes in its address's fragment,
  // which is never sent to the server.
  const tokenFragment = token ? `&token=${encodeURIComponent(token)}` : '';
  list.replaceChildren(...recordings.map((r) => {
    const li = document.createElement('li');
    const when = new Date(r.modified_ms).toLocaleString();
    const file = Object.assign(document.createElement('a'), {
      href: `/history/recordings/${encodeURIComponent(r.name)}`, textContent: `${r.name}`, download: r.name,
    });
    downloadOnClick(file, r.name);
    const replay = Object.assign(document.createElement('a'), {
      href: `/replay.html#log=${encodeURIComponent(`/history/recordings/${r.name}/states.jsonl`)}${tokenFragment}`,
      textContent: 'replay in 3D', target: '_blank', rel: 'noopener',
    });
    li.append(file, ` — ${(r.bytes / 1e6).toFixed(2)} MB, last written ${when} — `, replay);
    return li;
  }));
  if (!recordings.length) list.replaceChildren(Object.assign(document.createElement('li'), { textContent: 'No recordings yet.' }));
}

el('filters').addEventListener('submit', (e) => { e.preventDefault(); refresh(); });
for (const id of ['f-session', 'f-category', 'f-limit']) el(id).addEventListener('change', refresh);
setInterval(() => { if (el('f-live').checked) refresh(); }, 2000);
if (await loadSessions()) refresh();
loadRecordings();
