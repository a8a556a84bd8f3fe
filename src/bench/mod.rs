//! Component-bench recordings: reading them, identifying component parameters from them, and
//! replaying them through a component law.
