//! whole-body vibration evaluation
