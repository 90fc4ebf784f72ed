// FMI 2.0 exports of the compaction FMU
