// The patients' store: pseudonymous patients and their visits (one analysed
// walk each), kept in IndexedDB on this device beside the live recordings
// (pkg/live/store.js), plus the one file format that backs them up or moves
// them to another tablet.
//
// Nothing here estimates: a visit keeps the core's own summary of its
// analysis (the `visitSummary` every analysis comes with, src/longitudinal/),
// and the comparison across visits is asked of the core (`compareVisits`).
//
// Schema (database `shankgait-patients`, version 1):
//   patients  key id: {id, code, notes, population, created_ms}; `code` is the
//             clinic's pseudonym (no name is asked for), unique on this device
//             (index `code`); `population` (`POPULATIONS`: "stroke" for now) picks
//             the thresholds the comparison judges change against
//   visits    key id: {id, patient, date: "YYYY-MM-DD", test, notes, filed_ms,
//             summary, result?, days?} (index `patient`); `result` is the whole
//             analysis result of a trial-length walk; a free-living recording
//             (which can hold 100 000 strides) keeps only its summary and its
//             per-day outcomes `days: {left?, right?}` (conventions §4.1)
// Deleting a patient deletes its visits in the same transaction: nothing of
// the patient stays behind.
//
// Export file (`EXPORT_FORMAT`, version `EXPORT_VERSION`):
//   {format, version, exported_at, patients: [{...patient, visits: [visit…]}]}
// Import validates the whole file before writing anything and writes it in one
// transaction, so a bad file leaves the store as it was. Records keep their
// ids, so importing a file twice changes nothing the second time; a patient
// already here (same id, or same code under another id) keeps its record and
// gains the visits it lacks.

const DB_NAME = 'shankgait-patients';
const DB_VERSION = 1;
export const EXPORT_FORMAT = 'shankgait-patients';
export const EXPORT_VERSION = 1;

/** The tests a visit can record, value → label. */
export const VISIT_TESTS = {
  '10mwt': '10-metre walk test',
  'free-walk': 'Free walk',
  treadmill: 'Treadmill',
  'free-living': 'Free living',
};
/**
 * The populations the core has published thresholds for (src/longitudinal/
 * `Population`), value → words; the first is the default.
 */
export const POPULATIONS = { stroke: 'after stroke' };
const DEFAULT_POPULATION = 'stroke';

/** A request or transaction as a Promise; a full disk says so in words. */
function settled(target) {
  return new Promise((resolve, reject) => {
    // A failed request's error reaches its transaction's `onerror` before
    // the transaction's own `error` is set: read it from the request.
    const fail = (event) => reject(storageError(event?.target?.error ?? target.error));
    if ('oncomplete' in target) {
      target.oncomplete = () => resolve();
      target.onabort = target.onerror = fail;
    } else {
      target.onsuccess = () => resolve(target.result);
      target.onerror = fail;
    }
  });
}

function storageError(error) {
  if (error?.name === 'QuotaExceededError') {
    return new Error('This device has no room left for the patients’ records: nothing was saved. Free some space (export and delete old recordings) and try again.');
  }
  if (error?.name === 'ConstraintError') return new Error('A patient with this code already exists on this device: pick it from the list, or choose another code.');
  return error ?? new Error('the patients’ store refused the write');
}

function openDatabase() {
  const request = indexedDB.open(DB_NAME, DB_VERSION);
  request.onupgradeneeded = () => {
    const db = request.result;
    db.createObjectStore('patients', { keyPath: 'id' }).createIndex('code', 'code', { unique: true });
    db.createObjectStore('visits', { keyPath: 'id' }).createIndex('patient', 'patient');
  };
  return settled(request);
}

const DATE_PATTERN = /^\d{4}-\d{2}-\d{2}$/;

/** True for a real calendar date written YYYY-MM-DD. */
function isCalendarDate(text) {
  if (typeof text !== 'string' || !DATE_PATTERN.test(text)) return false;
  const date = new Date(`${text}T00:00:00Z`);
  return !Number.isNaN(date.getTime()) && date.toISOString().startsWith(text);
}

/** Trim a patient code; rejects an empty one with a message for the form. */
function cleanCode(code) {
  const trimmed = String(code ?? '').trim();
  if (!trimmed) throw new Error('Enter a patient code (a pseudonym, not a name).');
  if (trimmed.length > 64) throw new Error('A patient code has at most 64 characters.');
  return trimmed;
}

/** The problems of one patient record of an export, each a sentence naming its place. */
function patientProblems(patient, where) {
  const problems = [];
  if (typeof patient !== 'object' || patient === null || Array.isArray(patient)) return [`${where} is not a patient record`];
  if (typeof patient.id !== 'string' || !patient.id) problems.push(`${where}.id must be a non-empty text`);
  if (typeof patient.code !== 'string' || !patient.code.trim()) problems.push(`${where}.code must be a non-empty text`);
  if (patient.notes != null && typeof patient.notes !== 'string') problems.push(`${where}.notes must be text`);
  if (patient.population != null && !(patient.population in POPULATIONS)) {
    problems.push(`${where}.population must be one of ${Object.keys(POPULATIONS).join(', ')} (found ${JSON.stringify(patient.population)})`);
  }
  if (!Array.isArray(patient.visits)) {
    problems.push(`${where}.visits must be a list`);
    return problems;
  }
  patient.visits.forEach((visit, i) => problems.push(...visitProblems(visit, `${where}.visits[${i}]`)));
  return problems;
}

function visitProblems(visit, where) {
  if (typeof visit !== 'object' || visit === null || Array.isArray(visit)) return [`${where} is not a visit record`];
  const problems = [];
  if (typeof visit.id !== 'string' || !visit.id) problems.push(`${where}.id must be a non-empty text`);
  if (!isCalendarDate(visit.date)) problems.push(`${where}.date must be a date written YYYY-MM-DD (found ${JSON.stringify(visit.date)})`);
  if (!(visit.test in VISIT_TESTS)) {
    problems.push(`${where}.test must be one of ${Object.keys(VISIT_TESTS).join(', ')} (found ${JSON.stringify(visit.test)})`);
  }
  if (visit.notes != null && typeof visit.notes !== 'string') problems.push(`${where}.notes must be text`);
  // The summary's layout is the core's; its version is what tells one.
  if (!Number.isInteger(visit.summary?.summary_version)) problems.push(`${where}.summary is not a shankgait visit summary (no summary_version)`);
  return problems;
}

/**
 * The patients of an export file's text, validated; throws one Error listing
 * every problem found (the first ten) when the file cannot be imported.
 */
function parseExport(text) {
  let file;
  try {
    file = JSON.parse(text);
  } catch (error) {
    throw new Error(`This is not a patients file: it is not valid JSON (${error.message}).`);
  }
  if (file?.format !== EXPORT_FORMAT) {
    throw new Error(`This is not a shankgait patients file (its "format" should be "${EXPORT_FORMAT}").`);
  }
  if (!Number.isInteger(file.version) || file.version < 1 || file.version > EXPORT_VERSION) {
    throw new Error(`This patients file is of version ${JSON.stringify(file.version)}; this app reads versions 1 to ${EXPORT_VERSION}. Update the app to import it.`);
  }
  if (!Array.isArray(file.patients)) throw new Error('This patients file has no "patients" list.');
  const problems = file.patients.flatMap((patient, i) => patientProblems(patient, `patients[${i}]`));
  const ids = file.patients.flatMap((patient) => patient.visits ?? []).map((visit) => visit?.id);
  const repeated = ids.find((id, i) => ids.indexOf(id) !== i);
  if (repeated) problems.push(`visit id ${JSON.stringify(repeated)} appears more than once`);
  if (problems.length) {
    const more = problems.length > 10 ? ` (and ${problems.length - 10} more)` : '';
    throw new Error(`This patients file cannot be imported; nothing was changed:\n• ${problems.slice(0, 10).join('\n• ')}${more}`);
  }
  return file.patients;
}

/** Case-insensitive match of a search text against a patient's code and notes and its visits' notes. */
function matches(query, patient, visits) {
  const needle = query.trim().toLocaleLowerCase();
  if (!needle) return true;
  return [patient.code, patient.notes, ...visits.map((visit) => visit.notes)].some((text) => text?.toLocaleLowerCase().includes(needle));
}

/** Patient fields kept in the store and in an export, without its visits. */
const patientRecord = ({ id, code, notes = '', population = DEFAULT_POPULATION, created_ms = Date.now() }) => ({
  id,
  code: code.trim(),
  notes,
  population,
  created_ms,
});

export class PatientStore {
  static async open() {
    return new PatientStore(await openDatabase());
  }

  constructor(db) {
    this.db = db;
  }

  /** Create a patient; rejects when the code is empty or already used here. */
  async createPatient({ code, notes = '', population = DEFAULT_POPULATION }) {
    const patient = patientRecord({ id: crypto.randomUUID(), code: cleanCode(code), notes, population });
    const transaction = this.db.transaction('patients', 'readwrite');
    transaction.objectStore('patients').add(patient);
    await settled(transaction);
    return patient;
  }

  /** Change a patient's code, notes or population. */
  async updatePatient(id, changes) {
    const transaction = this.db.transaction('patients', 'readwrite');
    const patients = transaction.objectStore('patients');
    const patient = await settled(patients.get(id));
    if (!patient) throw new Error('This patient is no longer on this device.');
    const updated = { ...patient, ...changes };
    if ('code' in changes) updated.code = cleanCode(changes.code);
    patients.put(updated);
    await settled(transaction);
    return updated;
  }

  async patient(id) {
    return settled(this.db.transaction('patients').objectStore('patients').get(id));
  }

  /** Every patient whose code or notes (or a visit's notes) contain `query`, by code. */
  async patients(query = '') {
    const transaction = this.db.transaction(['patients', 'visits']);
    const [patients, visits] = await Promise.all([
      settled(transaction.objectStore('patients').getAll()),
      settled(transaction.objectStore('visits').getAll()),
    ]);
    return patients
      .filter((patient) => matches(query, patient, visits.filter((visit) => visit.patient === patient.id)))
      .sort((a, b) => a.code.localeCompare(b.code, undefined, { numeric: true }));
  }

  /** A patient's visits, oldest first (then by filing time). */
  async visits(patientId) {
    const visits = await settled(this.db.transaction('visits').objectStore('visits').index('patient').getAll(patientId));
    return visits.sort((a, b) => a.date.localeCompare(b.date) || a.filed_ms - b.filed_ms);
  }

  /**
   * File a visit under a patient: an existing one (`visit.patient`, its id)
   * or one created with it in the same transaction (`newPatient`), so a
   * failed filing never leaves an empty patient behind.
   * @param {{patient?: string, date: string, test: string, notes?: string,
   *   summary: object, result?: object, days?: object}} visit
   * @param {{code: string, notes?: string, population?: string}} [newPatient]
   * @returns {Promise<{patient: object, visit: object}>}
   */
  async addVisit(visit, newPatient) {
    const problems = visitProblems({ id: 'new', ...visit }, 'the visit');
    if (problems.length) throw new Error(`The visit cannot be filed: ${problems.join('; ')}.`);
    const created = newPatient && patientRecord({ ...newPatient, id: crypto.randomUUID(), code: cleanCode(newPatient.code) });
    const transaction = this.db.transaction(['patients', 'visits'], 'readwrite');
    const committed = settled(transaction);
    const patients = transaction.objectStore('patients');
    let patient = created;
    let record;
    try {
      if (created) {
        patients.add(created);
      } else {
        patient = await settled(patients.get(visit.patient));
        if (!patient) throw new Error('This patient is no longer on this device.');
      }
      record = { notes: '', ...visit, patient: patient.id, id: crypto.randomUUID(), filed_ms: Date.now() };
      // Throws at once for a record that cannot be stored (DataCloneError).
      transaction.objectStore('visits').add(record);
    } catch (error) {
      // Nothing of the filing is kept: not the patient created with it.
      transaction.abort();
      committed.catch(() => undefined);
      throw storageError(error);
    }
    await committed;
    return { patient, visit: record };
  }

  async deleteVisit(id) {
    const transaction = this.db.transaction('visits', 'readwrite');
    transaction.objectStore('visits').delete(id);
    await settled(transaction);
  }

  /** Delete a patient and every visit of it, in one transaction. */
  async deletePatient(id) {
    const transaction = this.db.transaction(['patients', 'visits'], 'readwrite');
    const visits = transaction.objectStore('visits');
    for (const key of await settled(visits.index('patient').getAllKeys(id))) visits.delete(key);
    transaction.objectStore('patients').delete(id);
    await settled(transaction);
  }

  /**
   * The export file of the given patients (every patient when `ids` is
   * omitted), as an object ready for JSON.stringify.
   */
  async exportPatients(ids) {
    const patients = ids ? await Promise.all(ids.map((id) => this.patient(id))) : await this.patients();
    return {
      format: EXPORT_FORMAT,
      version: EXPORT_VERSION,
      exported_at: new Date().toISOString(),
      patients: await Promise.all(
        patients.filter(Boolean).map(async (patient) => ({ ...patient, visits: await this.visits(patient.id) })),
      ),
    };
  }

  /**
   * Import an export file's text: validated whole, then written in one
   * transaction. Visits already here (same id) are left as they are.
   * @returns {Promise<{patients: number, visitsAdded: number, visitsPresent: number}>}
   */
  async importPatients(text) {
    const imported = parseExport(text);
    const transaction = this.db.transaction(['patients', 'visits'], 'readwrite');
    const patients = transaction.objectStore('patients');
    const visits = transaction.objectStore('visits');
    const counts = { patients: imported.length, visitsAdded: 0, visitsPresent: 0 };
    for (const { visits: patientVisits, ...patient } of imported) {
      // The same patient: the same id (an earlier import), or the same code
      // (filed on both tablets); the record here is kept as it is.
      const here = (await settled(patients.get(patient.id))) ?? (await settled(patients.index('code').get(patient.code.trim())));
      if (!here) patients.put(patientRecord(patient));
      for (const visit of patientVisits) {
        if (await settled(visits.getKey(visit.id))) {
          counts.visitsPresent++;
        } else {
          visits.put({ notes: '', ...visit, patient: here?.id ?? patient.id });
          counts.visitsAdded++;
        }
      }
    }
    await settled(transaction);
    return counts;
  }
}
