// The "File under a patient" panel of the file page (app.js) and the live
// page (live.js): once an analysis result is on screen, pick a patient (or
// create one by its code), the visit's date, test and notes, and file it in
// the patients' store (pkg/patients/store.js). The visit's summary is the
// core's, made with the analysis (the `shankgait-result` event's
// `visitSummary`); nothing is computed here.
//
// A trial-length walk keeps its whole result; a free-living recording keeps
// only its summary and per-day outcomes (it can hold 100 000 strides).

import { element } from './pkg/dom.js';
import { PatientStore, VISIT_TESTS } from './pkg/patients/store.js';
import { isFreeLiving } from './pkg/free-living.js';
import { legsOf } from './pkg/report.js';

const NEW_PATIENT = '';

/** Today on this device's calendar, YYYY-MM-DD (what `<input type=date>` takes). */
export function today() {
  const now = new Date();
  return new Date(now.getTime() - now.getTimezoneOffset() * 60_000).toISOString().slice(0, 10);
}

/** What a visit keeps of a result: all of a walk, the summary and days of free living. */
function storedPart(result, test) {
  if (test !== 'free-living' && !isFreeLiving(result)) return { result };
  return { days: Object.fromEntries(legsOf(result).map(([leg, legResult]) => [leg, legResult.real_world?.per_day ?? []])) };
}

/**
 * A form control with its label beside it (not around it: a label around a
 * select would take the chosen option's text into its name).
 */
function labelled(text, control) {
  control.id = `filing-${control.name}`;
  const field = element('div', { class: 'field' });
  field.append(element('label', { for: control.id }, text), control);
  return field;
}

export class FilingPanel {
  /**
   * @param {HTMLElement} container an empty, hidden section the panel fills.
   * @param {{testFor?: (result: object) => string}} [options] the test a new
   *   visit starts with (by default a 10-metre walk test, free living for a
   *   recording of days).
   */
  constructor(container, { testFor = (result) => (isFreeLiving(result) ? 'free-living' : '10mwt') } = {}) {
    this.container = container;
    this.testFor = testFor;
    this.result = null;
    this.visitSummary = null;
    this.storeReady = PatientStore.open();
    this.build();
  }

  build() {
    const select = (name, options) => {
      const control = element('select', { name });
      control.append(...Object.entries(options).map(([value, label]) => new Option(label, value)));
      return control;
    };
    this.patientSelect = element('select', { name: 'patient' });
    this.codeInput = element('input', { name: 'code', autocomplete: 'off', spellcheck: 'false', maxlength: '64' });
    this.newPatientFields = labelled('New patient code (a pseudonym, no name)', this.codeInput);
    this.dateInput = element('input', { name: 'date', type: 'date', required: '' });
    this.testSelect = select('test', VISIT_TESTS);
    this.notesInput = element('textarea', { name: 'notes', rows: '2' });
    this.fileButton = element('button', { type: 'button', class: 'primary', 'data-role': 'file-visit' }, 'File visit');
    this.status = element('p', { 'data-role': 'filing-status', role: 'status' });
    const fields = element('div', { class: 'grid' });
    fields.append(labelled('Patient', this.patientSelect), labelled('Visit date', this.dateInput), labelled('Test', this.testSelect));
    const title = element('h2', { id: 'filing-title' }, 'File under a patient');
    this.container.classList.add('card', 'filing');
    this.container.setAttribute('aria-labelledby', 'filing-title');
    this.container.append(
      title,
      element('p', { class: 'hint' }, 'The visit is kept on this device only, with the patient’s other visits (Patients page).'),
      fields,
      this.newPatientFields,
      labelled('Notes', this.notesInput),
      this.fileButton,
      this.status,
    );
    this.patientSelect.addEventListener('change', () => this.showNewPatientFields());
    this.fileButton.addEventListener('click', () => this.file());
  }

  showNewPatientFields() {
    this.newPatientFields.hidden = this.patientSelect.value !== NEW_PATIENT;
  }

  /**
   * Offer the panel for a result just shown.
   * @param {{result: object, visitSummary: object|null}} detail the `shankgait-result` event's.
   */
  async offer({ result, visitSummary }) {
    this.result = result;
    this.visitSummary = visitSummary;
    this.container.hidden = false;
    if (!visitSummary) {
      this.fileButton.disabled = true;
      this.setStatus('This analysis has no valid stride: there is nothing to file under a patient.', { error: true });
      return;
    }
    let patients;
    try {
      patients = await (await this.storeReady).patients();
    } catch (error) {
      this.fileButton.disabled = true;
      this.setStatus(`The patients’ store is unavailable: ${error.message}`, { error: true });
      return;
    }
    const previous = this.patientSelect.value;
    this.patientSelect.replaceChildren(
      new Option('New patient…', NEW_PATIENT),
      ...patients.map((patient) => new Option(patient.code, patient.id)),
    );
    if (patients.some((patient) => patient.id === previous)) this.patientSelect.value = previous;
    this.showNewPatientFields();
    this.dateInput.value ||= today();
    this.testSelect.value = this.testFor(result);
    this.notesInput.value = '';
    this.fileButton.disabled = false;
    this.setStatus('');
  }

  setStatus(text, { error = false, link } = {}) {
    this.status.className = error ? 'error' : '';
    this.status.replaceChildren(text);
    if (link) this.status.append(' ', element('a', { href: link.href }, link.text));
  }

  async file() {
    this.fileButton.disabled = true;
    this.setStatus('Filing…');
    try {
      const test = this.testSelect.value;
      const store = await this.storeReady;
      const newPatient = this.patientSelect.value === NEW_PATIENT ? { code: this.codeInput.value } : undefined;
      const visit = {
        date: this.dateInput.value,
        test,
        notes: this.notesInput.value.trim(),
        summary: this.visitSummary,
        ...storedPart(this.result, test),
      };
      if (!newPatient) visit.patient = this.patientSelect.value;
      const { patient } = await store.addVisit(visit, newPatient);
      if (newPatient) {
        this.patientSelect.append(new Option(patient.code, patient.id));
        this.patientSelect.value = patient.id;
        this.codeInput.value = '';
        this.showNewPatientFields();
      }
      this.setStatus(`Filed under ${patient.code} (${visit.date}).`, {
        link: { href: `patients.html#${encodeURIComponent(patient.id)}`, text: 'See the patient’s visits' },
      });
    } catch (error) {
      this.fileButton.disabled = false;
      this.setStatus(`Not filed: ${error.message}`, { error: true });
    }
  }
}
