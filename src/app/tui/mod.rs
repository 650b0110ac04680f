//! The interactive explorer: state / update / view, background workers.
