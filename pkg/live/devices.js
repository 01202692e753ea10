// Device links of the live view: Web Bluetooth and Web Serial. This file only
// does I/O — connect, start the stream, hand every notification or serial
// chunk to `onData` with its arrival time, reconnect with back-off after a
// drop. The bytes are decoded by the Rust protocol parsers (src/protocols,
// through ./worker.js); nothing here looks inside a frame.
//
// UUIDs and start commands are the vendors' published ones, collected in
// shared/docs/devices.md (Movella DOT BLE services specification, Movesense
// GATT SensorData Protocol, Polar BLE SDK (PMD service), WitMotion manuals,
// MicroStrain MIP and 3DM-GX2 data-communications protocols, Nordic UART
// Service for the project's open protocol, docs/open-protocol.md).
//
// The Polar control point is driven by Rust: every indication goes to
// `onData` (so the decoder reads its factors from it, and the store keeps
// it) and to the `plan` callback, which asks the core (`polarNextStep`)
// what to write next; this file only writes and waits.

/** Movella DOT UUIDs: base `1517xxxx-4947-11e9-8646-d663bd873d93`. */
const dot = (short) => `1517${short}-4947-11e9-8646-d663bd873d93`;
/** Nordic UART Service, used by the open protocol over BLE. */
const NUS = {
  service: '6e400001-b5a3-f393-e0a9-e50e24dcca9e',
  notify: '6e400003-b5a3-f393-e0a9-e50e24dcca9e',
};
/** Polar Measurement Data service: control point (write + indicate) and data (notify). */
const PMD = {
  service: 'fb005c80-02e7-f387-1cad-8acd2d8df0c8',
  control: 'fb005c81-02e7-f387-1cad-8acd2d8df0c8',
  data: 'fb005c82-02e7-f387-1cad-8acd2d8df0c8',
};
/** How long a sensor may take to answer on its control point, ms. */
const CONTROL_POINT_TIMEOUT_MS = 5000;
/** Pause between two serial commands, ms: MicroStrain devices answer each before the next. */
const SERIAL_COMMAND_GAP_MS = 50;
/** The standard Battery Service and Battery Level characteristic. */
const BATTERY_SERVICE = 'battery_service';
const BATTERY_LEVEL = 'battery_level';

/**
 * How to stream from each device kind. `ble`: service, notify characteristic,
 * and optionally a control characteristic with the start/stop commands, or
 * (`planned`) one whose requests the core plans from the sensor's answers.
 * `serial`: the port settings, and the commands written to start and stop
 * the stream. Commands are lists of byte arrays, written in order.
 * `rate_hz`: the rate the device is started at (places samples of
 * protocols without time stamps).
 */
export const DEVICE_KINDS = {
  'open-binary': { label: 'DIY board, open protocol (binary)', rate_hz: 100, ble: NUS, serial: { baudRate: 921600 } },
  'open-text': { label: 'DIY board, open protocol (text)', rate_hz: 100, ble: NUS, serial: { baudRate: 115200 } },
  'movella-dot': {
    label: 'Movella DOT',
    rate_hz: 60,
    ble: {
      service: dot('2000'),
      notify: dot('2003'),
      control: dot('2001'),
      // Measure, start / stop, payload mode 21 "rate quantities".
      start: [[0x01, 0x01, 0x15]],
      stop: [[0x01, 0x00, 0x15]],
    },
  },
  movesense: {
    label: 'Movesense (gatt_sensordata_app)',
    rate_hz: 104,
    ble: {
      service: '34802252-7185-4d5d-b431-630e7050e8f0',
      notify: '34800002-7185-4d5d-b431-630e7050e8f0',
      control: '34800001-7185-4d5d-b431-630e7050e8f0',
      // Subscribe (01) with reference 99 to /Meas/IMU6/104; unsubscribe (02) it.
      start: [[0x01, 99, ...new TextEncoder().encode('/Meas/IMU6/104')]],
      stop: [[0x02, 99]],
    },
  },
  'polar-verity-sense': {
    label: 'Polar Verity Sense',
    // Its ACC streams at 52 Hz only (outside SDK mode); the core picks the
    // rate ACC and GYRO share from their settings replies.
    rate_hz: 52,
    ble: {
      service: PMD.service,
      notify: PMD.data,
      control: PMD.control,
      planned: true,
      // The PMD service is not advertised: find the sensor by its name.
      filters: [{ namePrefix: 'Polar' }],
      // Stop ACC (type 2) and GYRO (type 5).
      stop: [
        [0x03, 0x02],
        [0x03, 0x05],
      ],
    },
  },
  'witmotion-ble': {
    label: 'WitMotion WT901BLE',
    rate_hz: 100,
    ble: {
      service: '0000ffe5-0000-1000-8000-00805f9a34fb',
      notify: '0000ffe4-0000-1000-8000-00805f9a34fb',
    },
  },
  'witmotion-serial': { label: 'WitMotion (serial / USB)', rate_hz: 100, serial: { baudRate: 115200 } },
  'microstrain-mip': {
    label: 'MicroStrain 3DM-GX3/GX5 (MIP)',
    // Decimation 10 of the 1000 Hz IMU base rate of the 3DM-GX3 and GX5
    // (a GX4's 500 Hz base gives 50 Hz; the time stamps place samples either way).
    rate_hz: 100,
    serial: {
      baudRate: 115200,
      start: [
        // Set to idle (01/02).
        [0x75, 0x65, 0x01, 0x02, 0x02, 0x02, 0xe1, 0xc7],
        // IMU message format (0C/08), new: scaled accel 04, scaled gyro 05,
        // GPS-correlation time stamp 12, each at decimation 10.
        [0x75, 0x65, 0x0c, 0x0d, 0x0d, 0x08, 0x01, 0x03, 0x04, 0x00, 0x0a, 0x05, 0x00, 0x0a, 0x12, 0x00, 0x0a, 0x45, 0xa1],
        // Enable the IMU data stream (0C/11: apply, IMU, on).
        [0x75, 0x65, 0x0c, 0x05, 0x05, 0x11, 0x01, 0x01, 0x01, 0x04, 0x1a],
        // Resume (01/06): leave idle and stream.
        [0x75, 0x65, 0x01, 0x02, 0x02, 0x06, 0xe5, 0xcb],
      ],
      stop: [[0x75, 0x65, 0x01, 0x02, 0x02, 0x02, 0xe1, 0xc7]],
    },
  },
  'inertia-link': {
    label: 'MicroStrain Inertia-Link / 3DM-GX2 (the thesis\' sensor)',
    rate_hz: 100,
    serial: {
      baudRate: 115200,
      // Continuous mode (C4, confirmation C1 29) of the acceleration and
      // angular-rate command C2; stopped by FA 75 B4.
      start: [[0xc4, 0xc1, 0x29, 0xc2]],
      stop: [[0xfa, 0x75, 0xb4]],
    },
  },
};

/** Reconnection delays, ms: doubling from the first, capped at the last. */
export const RECONNECT_DELAYS_MS = [250, 500, 1000, 2000, 4000];

/** Seconds on the session's time axis now (wall clock, so a reload continues it). */
export const sessionTime = (started_ms) => (performance.timeOrigin + performance.now() - started_ms) / 1000;

const wait = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/**
 * One sensor on one link. Subclasses implement `open()` (connect and start
 * streaming; resolve once data can flow) and `close()`. Callbacks:
 * `onData(bytes: Uint8Array)`, `onState({state, attempt?, message?, battery_pct?})`
 * with state 'connecting' | 'streaming' | 'reconnecting' | 'stopped' | 'failed',
 * `onSegment()` before data of a new connection, and, for a planned control
 * point, `plan(responses: Uint8Array[])` resolving to `{write, wait, rate_hz}`
 * (the core's `polarNextStep`).
 */
class Link {
  constructor(kind, { onData, onState, onSegment, plan }) {
    this.kind = kind;
    this.config = DEVICE_KINDS[kind];
    if (!this.config) throw new Error(`no link settings for device kind '${kind}'`);
    Object.assign(this, { onData, onState, onSegment, plan });
    this.stopped = false;
  }

  /** Connect, then keep the link up until `stop()`. */
  async start() {
    this.onState({ state: 'connecting' });
    await this.connect();
  }

  async connect() {
    this.onSegment();
    await this.open();
    this.onState({ state: 'streaming', battery_pct: this.battery_pct });
  }

  /** After a drop: retry with back-off until connected or stopped. */
  async reconnect(message) {
    if (this.stopped || this.reconnecting) return;
    this.reconnecting = true;
    for (let attempt = 1; !this.stopped; attempt++) {
      this.onState({ state: 'reconnecting', attempt, message });
      await wait(RECONNECT_DELAYS_MS[Math.min(attempt, RECONNECT_DELAYS_MS.length) - 1]);
      if (this.stopped) break;
      try {
        await this.connect();
        break;
      } catch (error) {
        message = error.message;
      }
    }
    this.reconnecting = false;
  }

  async stop() {
    this.stopped = true;
    try {
      await this.close();
    } finally {
      this.onState({ state: 'stopped' });
    }
  }
}

/** A Web Bluetooth sensor: GATT operations queued one at a time (concurrent ones fail). */
export class BleLink extends Link {
  /** Ask the user for a device (needs a user gesture); `{device, name}`. */
  static async request(kind) {
    const { ble } = DEVICE_KINDS[kind] ?? {};
    if (!ble) throw new Error(`${kind} does not stream over Bluetooth; use a serial port`);
    if (!navigator.bluetooth) throw new Error('this browser has no Web Bluetooth (use Chrome or Edge on Android, ChromeOS, Windows or macOS)');
    return navigator.bluetooth.requestDevice({
      filters: ble.filters ?? [{ services: [ble.service] }],
      optionalServices: [ble.service, BATTERY_SERVICE],
    });
  }

  /**
   * The device of a stored session's `{id}` among those this site may use
   * without a chooser, or null (the browser keeps no permission, or does not
   * say: then the chooser is needed).
   */
  static async remembered({ id }) {
    const devices = (await navigator.bluetooth?.getDevices?.().catch(() => [])) ?? [];
    return devices.find((device) => device.id === id) ?? null;
  }

  constructor(kind, device, callbacks) {
    super(kind, callbacks);
    this.device = device;
    this.name = sensorName('ble', device);
    this.onNotification = (event) => this.onData(bytesOf(event.target.value));
    this.onDisconnected = () => this.reconnect('the sensor disconnected');
    device.addEventListener('gattserverdisconnected', this.onDisconnected);
  }

  async open() {
    const { ble } = this.config;
    const server = await this.device.gatt.connect();
    const service = await server.getPrimaryService(ble.service);
    this.characteristic = await service.getCharacteristic(ble.notify);
    this.characteristic.removeEventListener('characteristicvaluechanged', this.onNotification);
    this.characteristic.addEventListener('characteristicvaluechanged', this.onNotification);
    await this.characteristic.startNotifications();
    if (ble.control) {
      this.control = await service.getCharacteristic(ble.control);
      if (ble.planned) await this.runPlan();
      else for (const command of ble.start) await this.control.writeValueWithResponse(Uint8Array.from(command));
    }
    this.battery_pct = await this.readBattery(server);
  }

  /**
   * Drive a control point the core plans (Polar PMD): write what the plan
   * says, wait for the indication, hand it to `onData` and the plan, until
   * the plan says the streams run.
   */
  async runPlan() {
    const responses = [];
    let answered = null;
    this.control.removeEventListener('characteristicvaluechanged', this.onControlIndication);
    this.onControlIndication = (event) => {
      const bytes = bytesOf(event.target.value);
      this.onData(bytes);
      responses.push(bytes);
      answered?.();
    };
    this.control.addEventListener('characteristicvaluechanged', this.onControlIndication);
    await this.control.startNotifications();
    for (;;) {
      const seen = responses.length;
      const step = await this.plan([...responses]);
      if (step.rate_hz != null) return;
      // The continuation waited for came while the core was asked: ask again.
      if (step.wait && responses.length > seen) continue;
      let timer;
      const answer = new Promise((resolve, reject) => {
        timer = setTimeout(() => reject(new Error('the sensor did not answer on its control point')), CONTROL_POINT_TIMEOUT_MS);
        answered = resolve;
      });
      try {
        if (!step.wait) await this.control.writeValueWithResponse(step.write);
        await answer;
      } finally {
        clearTimeout(timer);
        answered = null;
      }
    }
  }

  /** Battery level, %, or null when the sensor has no Battery Service. */
  async readBattery(server) {
    try {
      const level = await (await server.getPrimaryService(BATTERY_SERVICE)).getCharacteristic(BATTERY_LEVEL);
      return (await level.readValue()).getUint8(0);
    } catch {
      return null;
    }
  }

  async close() {
    this.device.removeEventListener('gattserverdisconnected', this.onDisconnected);
    if (!this.device.gatt.connected) return;
    for (const command of this.config.ble.stop ?? []) {
      await this.control?.writeValueWithResponse(Uint8Array.from(command)).catch(() => undefined);
    }
    this.device.gatt.disconnect();
  }
}

/** A Web Serial sensor: a read loop over a rolling reader, reopened after errors. */
export class SerialLink extends Link {
  /** Ask the user for a port (needs a user gesture). */
  static async request(kind) {
    if (!DEVICE_KINDS[kind]?.serial) throw new Error(`${kind} does not stream over a serial port; use Bluetooth`);
    if (!navigator.serial) throw new Error('this browser has no Web Serial (use Chrome or Edge on a computer)');
    return navigator.serial.requestPort();
  }

  /**
   * The port of a stored session's `{usbVendorId, usbProductId}` among those
   * this site may use without a chooser, leaving out `taken` ones; null when
   * none or several match (two identical adapters cannot be told apart, and
   * a guess could swap the legs).
   */
  static async remembered({ usbVendorId, usbProductId }, taken = []) {
    if (usbVendorId == null || usbProductId == null) return null;
    const ports = (await navigator.serial?.getPorts?.().catch(() => [])) ?? [];
    const matching = ports.filter((port) => {
      const info = port.getInfo?.() ?? {};
      return !taken.includes(port) && info.usbVendorId === usbVendorId && info.usbProductId === usbProductId;
    });
    return matching.length === 1 ? matching[0] : null;
  }

  constructor(kind, port, callbacks) {
    super(kind, callbacks);
    this.port = port;
    this.name = sensorName('serial', port);
  }

  async open() {
    // A large buffer: the page may be busy drawing while bytes arrive.
    const { baudRate } = this.config.serial;
    await this.port.open({ baudRate, bufferSize: 1 << 16 });
    this.readLoop();
    await this.write(this.config.serial.start);
  }

  /** Write commands (lists of bytes) in order, a short pause after each. */
  async write(commands = []) {
    if (commands.length === 0 || !this.port.writable) return;
    const writer = this.port.writable.getWriter();
    try {
      for (const command of commands) {
        await writer.write(Uint8Array.from(command));
        await wait(SERIAL_COMMAND_GAP_MS);
      }
    } finally {
      writer.releaseLock();
    }
  }

  async readLoop() {
    while (!this.stopped && this.port.readable) {
      this.reader = this.port.readable.getReader();
      try {
        for (;;) {
          const { value, done } = await this.reader.read();
          if (done) break;
          if (value?.byteLength) this.onData(value);
        }
      } catch (error) {
        // BufferOverrunError / BreakError: the port stays open, take a new reader.
        if (this.port.readable && !this.stopped) {
          this.reader.releaseLock();
          continue;
        }
        this.reader.releaseLock();
        await this.port.close().catch(() => undefined);
        this.reconnect(error.message);
        return;
      }
      this.reader.releaseLock();
    }
  }

  async close() {
    await this.write(this.config.serial.stop).catch(() => undefined);
    await this.reader?.cancel().catch(() => undefined);
    await this.port.close().catch(() => undefined);
  }
}

/** The bytes of a characteristic's value (a DataView), copied. */
function bytesOf(view) {
  return new Uint8Array(view.buffer.slice(view.byteOffset, view.byteOffset + view.byteLength));
}

/**
 * What a chosen sensor is called on the page: a Bluetooth device's
 * advertised name (its id when it has none), a serial port's USB vendor and
 * product ids as the operating system lists them (`USB 1a86:7523`), or
 * `serial port` when the port does not say.
 */
export function sensorName(transport, handle) {
  if (transport === 'ble') return handle.name || handle.id;
  const { usbVendorId, usbProductId } = handle.getInfo?.() ?? {};
  const hex = (id) => id.toString(16).padStart(4, '0');
  return usbVendorId != null && usbProductId != null ? `USB ${hex(usbVendorId)}:${hex(usbProductId)}` : 'serial port';
}

/** What identifies a chosen device again after a reload: kept with the session. */
export function deviceIdentity({ kind, transport, handle }) {
  if (transport === 'ble') return { kind, transport, id: handle.id, name: handle.name ?? null };
  const { usbVendorId = null, usbProductId = null } = handle.getInfo?.() ?? {};
  return { kind, transport, usbVendorId, usbProductId };
}

/**
 * The default labels of the chosen sensors, `{leg: label}` for
 * `{leg: {transport, handle}}`: each one's `sensorName`, and where two legs'
 * names are the same (two adapters of one make, two sensors advertising one
 * name) the leg after it, `USB 1a86:7523 (left)`, so the cards differ.
 */
export function defaultSensorLabels(devices) {
  const names = Object.fromEntries(Object.entries(devices).map(([leg, { transport, handle }]) => [leg, sensorName(transport, handle)]));
  const counts = {};
  for (const name of Object.values(names)) counts[name] = (counts[name] ?? 0) + 1;
  return Object.fromEntries(Object.entries(names).map(([leg, name]) => [leg, counts[name] > 1 ? `${name} (${leg})` : name]));
}

/**
 * Under what a label the user gave a sensor is remembered (localStorage):
 * a Bluetooth sensor by its device id, wherever it is worn; a serial adapter
 * by its USB ids and the leg, since the browser cannot tell two adapters of
 * one make apart (Web Serial reports no serial number).
 */
export function sensorLabelKey(identity, leg) {
  if (identity.transport === 'ble') return `ble:${identity.id}`;
  const hex = (id) => (id == null ? '?' : id.toString(16).padStart(4, '0'));
  return `serial:${hex(identity.usbVendorId)}:${hex(identity.usbProductId)}:${leg}`;
}
