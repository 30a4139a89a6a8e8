//! Learning by observation: classifiers (C4.5 as Weka J48 does it, naive Bayes, kNN), ARFF, cross-validation and scores.
pub mod lbo;
