import type { AnalysisResult, VisitSummary } from './index.js';

/** `<shank-gait-analyzer example="…" worker="…">`: the whole analysis UI as one element. */
export class ShankGaitAnalyzer extends HTMLElement {
  /** The last result shown, or null. */
  readonly result: AnalysisResult | null;
  /** True while an analysis runs or once a file is picked or a result shown: a reload now would lose the person's work. */
  readonly inUse: boolean;
}

declare global {
  interface HTMLElementTagNameMap {
    'shank-gait-analyzer': ShankGaitAnalyzer;
  }
  interface HTMLElementEventMap {
    'shankgait-result': CustomEvent<{ result: AnalysisResult; visitSummary: VisitSummary | null }>;
    'shankgait-error': CustomEvent<{ message: string }>;
  }
}
