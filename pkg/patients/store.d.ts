// Types of ./store.js: the patients' store in IndexedDB and its export file.

import type { AnalysisResult, DayOutcomes, LegName, VisitSummary } from '../index.js';

export const EXPORT_FORMAT: 'shankgait-patients';
export const EXPORT_VERSION: 1;
export type VisitTest = '10mwt' | 'free-walk' | 'treadmill' | 'free-living';
/** Test → its label. */
export const VISIT_TESTS: Record<VisitTest, string>;
export type Population = 'stroke';
/** Population → its words ("after stroke"). */
export const POPULATIONS: Record<Population, string>;

export interface Patient {
  id: string;
  /** The clinic's pseudonym; unique on the device. */
  code: string;
  notes: string;
  population: Population;
  created_ms: number;
}

export interface StoredVisit {
  id: string;
  /** The patient's id. */
  patient: string;
  /** YYYY-MM-DD */
  date: string;
  test: VisitTest;
  notes: string;
  filed_ms: number;
  /** The core's summary, as the analysis gave it. */
  summary: VisitSummary;
  /** The whole result of a trial-length walk. */
  result?: AnalysisResult;
  /** The per-day outcomes of a free-living recording (which keeps no result). */
  days?: Partial<Record<LegName, DayOutcomes[]>>;
}

export interface ExportFile {
  format: typeof EXPORT_FORMAT;
  version: number;
  exported_at: string;
  patients: (Patient & { visits: StoredVisit[] })[];
}

export class PatientStore {
  static open(): Promise<PatientStore>;
  /** Rejects when the code is empty or already used on this device. */
  createPatient(patient: { code: string; notes?: string; population?: Population }): Promise<Patient>;
  updatePatient(id: string, changes: Partial<Pick<Patient, 'code' | 'notes' | 'population'>>): Promise<Patient>;
  patient(id: string): Promise<Patient | undefined>;
  /** Patients whose code or notes, or a visit's notes, contain `query` (any case), by code. */
  patients(query?: string): Promise<Patient[]>;
  /** Oldest first. */
  visits(patientId: string): Promise<StoredVisit[]>;
  /** File a visit under `visit.patient`, or under `newPatient` created in the same transaction. */
  addVisit(
    visit: Omit<StoredVisit, 'id' | 'filed_ms' | 'notes' | 'patient'> & { patient?: string; notes?: string },
    newPatient?: { code: string; notes?: string; population?: Population },
  ): Promise<{ patient: Patient; visit: StoredVisit }>;
  deleteVisit(id: string): Promise<void>;
  /** The patient and every visit of it, in one transaction. */
  deletePatient(id: string): Promise<void>;
  /** The given patients, or all. */
  exportPatients(ids?: string[]): Promise<ExportFile>;
  /** Validated whole, written in one transaction; visits already here are not added again. */
  importPatients(text: string): Promise<{ patients: number; visitsAdded: number; visitsPresent: number }>;
}
