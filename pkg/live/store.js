// The recording store of live sessions: every byte a sensor sends is kept in
// IndexedDB as it arrives, so that a session survives a reload, a crash or a
// dropped link and can be resumed, re-analysed or exported at any time.
//
// What is kept is the link's raw bytes with their arrival times, not decoded
// samples: the decoders and the clock mapping (src/wasm.rs `LiveSensor`) are
// deterministic, so replaying the bytes gives every sample back exactly, and
// a capture stays re-decodable should a decoder ever be fixed.
//
// Writes are batched (BATCH_INTERVAL_MS). IndexedDB commits asynchronously,
// so on `pagehide` (reload, closing the tab) the batch not yet committed is
// written synchronously to localStorage and moved into IndexedDB on the next
// load: a reload loses nothing. A browser or tablet crash can lose at most
// the last batch interval.
//
// A Polar sensor's control-point responses are stored as packets of its
// segment like its data notifications, in arrival order: they carry the
// factors the decoder needs, so a replayed or exported session decodes the
// same as it did live.
//
// Schema (database `shankgait-live`, version 1):
//   sessions  key id: {id, started_ms, kinds: {left?, right?}, devices: {left?, right?},
//             rate_hz, ended_ms?, note?}; a device is what finds it again after a
//             reload (pkg/live/devices.js `deviceIdentity`): {kind, transport, id, name}
//             for Bluetooth, {kind, transport, usbVendorId, usbProductId} for serial,
//             and `label`, the name the card showed (the user's, www/live.js); absent
//             in sessions recorded before labels
//   batches   key [session, leg, segment, first arrival_s]: {key, session, leg, segment,
//             arrival_s: Float64Array, lengths: Uint16Array, bytes: Uint8Array}
// A segment is one connection of one sensor (a new one after each reconnection).
// The key makes writing a batch twice harmless (the `pagehide` copy of a batch
// IndexedDB did commit after all) and sorts a session's batches for replay.

const DB_NAME = 'shankgait-live';
const DB_VERSION = 1;
/** Time between two IndexedDB writes, ms: short enough that a crash loses little. */
export const BATCH_INTERVAL_MS = 200;
/** localStorage key of the batches saved synchronously at `pagehide`. */
const PENDING_KEY = 'shankgait-live-pending';

/** A request or transaction as a Promise. */
function settled(target) {
  return new Promise((resolve, reject) => {
    if ('oncomplete' in target) {
      target.oncomplete = () => resolve();
      target.onabort = target.onerror = () => reject(target.error ?? new Error('the recording store refused the write'));
    } else {
      target.onsuccess = () => resolve(target.result);
      target.onerror = () => reject(target.error);
    }
  });
}

function openDatabase() {
  const request = indexedDB.open(DB_NAME, DB_VERSION);
  request.onupgradeneeded = () => {
    const db = request.result;
    db.createObjectStore('sessions', { keyPath: 'id' });
    db.createObjectStore('batches', { keyPath: 'key' });
  };
  return settled(request);
}

/** Every batch key of a session: arrays sort after every number and string. */
const sessionRange = (id) => IDBKeyRange.bound([id], [id, []]);

/** Packets of one leg and segment waiting to be written, concatenated. */
class PendingBatch {
  constructor(session, leg, segment) {
    Object.assign(this, { session, leg, segment });
    this.arrivals = [];
    this.lengths = [];
    this.chunks = [];
  }

  add(bytes, arrival_s) {
    this.arrivals.push(arrival_s);
    this.lengths.push(bytes.byteLength);
    this.chunks.push(bytes);
  }

  /** The IndexedDB record. */
  record() {
    const bytes = new Uint8Array(this.lengths.reduce((sum, n) => sum + n, 0));
    let offset = 0;
    for (const chunk of this.chunks) {
      bytes.set(chunk, offset);
      offset += chunk.byteLength;
    }
    return {
      key: [this.session, this.leg, this.segment, this.arrivals[0]],
      session: this.session,
      leg: this.leg,
      segment: this.segment,
      arrival_s: Float64Array.from(this.arrivals),
      lengths: Uint16Array.from(this.lengths),
      bytes,
    };
  }
}

/** A record as JSON-safe plain arrays (for localStorage) and back. */
const toPlain = (record) => ({
  ...record,
  arrival_s: [...record.arrival_s],
  lengths: [...record.lengths],
  bytes: [...record.bytes],
});
const fromPlain = (plain) => ({
  ...plain,
  arrival_s: Float64Array.from(plain.arrival_s),
  lengths: Uint16Array.from(plain.lengths),
  bytes: Uint8Array.from(plain.bytes),
});

/** The packets of a stored batch, in arrival order: `[{bytes, arrival_s}]`. */
export function packetsOf(record) {
  const packets = [];
  let offset = 0;
  record.lengths.forEach((length, i) => {
    packets.push({ bytes: record.bytes.subarray(offset, offset + length), arrival_s: record.arrival_s[i] });
    offset += length;
  });
  return packets;
}

export class SessionStore {
  /** Opens the database and moves batches saved at the last `pagehide` into it. */
  static async open() {
    const store = new SessionStore(await openDatabase());
    await store.recoverPending();
    return store;
  }

  constructor(db) {
    this.db = db;
    /** `${leg}/${segment}` → PendingBatch. */
    this.pending = new Map();
    this.timer = null;
    /** Packets committed to IndexedDB since the page loaded. */
    this.committedPackets = 0;
    this.onCommitted = null;
    this.saveOnHide = () => this.saveSynchronously();
    addEventListener('pagehide', this.saveOnHide);
  }

  async recoverPending() {
    const saved = localStorage.getItem(PENDING_KEY);
    if (!saved) return;
    const records = JSON.parse(saved).map(fromPlain);
    const transaction = this.db.transaction('batches', 'readwrite');
    for (const record of records) transaction.objectStore('batches').put(record);
    await settled(transaction);
    localStorage.removeItem(PENDING_KEY);
  }

  /** Create a session record. */
  async createSession(session) {
    const transaction = this.db.transaction('sessions', 'readwrite');
    transaction.objectStore('sessions').put(session);
    await settled(transaction);
    return session;
  }

  async updateSession(id, changes) {
    const transaction = this.db.transaction('sessions', 'readwrite');
    const sessions = transaction.objectStore('sessions');
    const session = await settled(sessions.get(id));
    if (session) sessions.put({ ...session, ...changes });
    await settled(transaction);
  }

  /** Every session, newest first. */
  async sessions() {
    const list = await settled(this.db.transaction('sessions').objectStore('sessions').getAll());
    return list.sort((a, b) => b.started_ms - a.started_ms);
  }

  async session(id) {
    return settled(this.db.transaction('sessions').objectStore('sessions').get(id));
  }

  /** A session's batches by leg, segment and time. */
  async batches(id) {
    return settled(this.db.transaction('batches').objectStore('batches').getAll(sessionRange(id)));
  }

  async deleteSession(id) {
    const transaction = this.db.transaction(['sessions', 'batches'], 'readwrite');
    transaction.objectStore('sessions').delete(id);
    transaction.objectStore('batches').delete(sessionRange(id));
    await settled(transaction);
  }

  /** Keep one packet; it is written with the next batch. */
  add(session, leg, segment, bytes, arrival_s) {
    const key = `${leg}/${segment}`;
    if (!this.pending.has(key)) this.pending.set(key, new PendingBatch(session, leg, segment));
    this.pending.get(key).add(bytes, arrival_s);
    this.timer ??= setTimeout(() => this.flush(), BATCH_INTERVAL_MS);
  }

  /** Write every pending packet now. */
  async flush() {
    clearTimeout(this.timer);
    this.timer = null;
    if (this.pending.size === 0) return;
    const records = [...this.pending.values()].map((batch) => batch.record());
    this.pending.clear();
    this.inFlight = records;
    const transaction = this.db.transaction('batches', 'readwrite');
    for (const record of records) transaction.objectStore('batches').put(record);
    try {
      await settled(transaction);
    } finally {
      if (this.inFlight === records) this.inFlight = null;
    }
    this.committedPackets += records.reduce((sum, record) => sum + record.lengths.length, 0);
    this.onCommitted?.(this.committedPackets);
  }

  /** At `pagehide`: the batches IndexedDB may not commit in time, to localStorage. */
  saveSynchronously() {
    const records = [...(this.inFlight ?? []), ...[...this.pending.values()].map((batch) => batch.record())];
    if (records.length === 0) return;
    const earlier = JSON.parse(localStorage.getItem(PENDING_KEY) ?? '[]');
    localStorage.setItem(PENDING_KEY, JSON.stringify([...earlier, ...records.map(toPlain)]));
    this.pending.clear();
  }
}
