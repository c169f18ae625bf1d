#!/usr/bin/env bash
# Every file the program writes goes through storage/'s one crash-safe writer: no source of the
# program (core/ dist/ phases/ launch/ storage/) other than storage/atomic_file.cpp (whole files)
# and storage/record_log.cpp (append-only records) opens a file for writing. Fails naming each
# offending line. First proves it can fail, on a planted offender.
set -euo pipefail
source_dir="${UNIPLANNER_SOURCE_DIR:-$(cd "$(dirname "$0")/../../.." && pwd)}"

# What opens, creates or changes a file other than through the writer.
pattern='\b(std::)?w?ofstream\b|\bstd::(basic_)?fstream\b|ios(_base)?::(out|app|trunc)\b'
pattern+='|\bfopen\s*\([^;]*"[^"]*[wa+][^"]*"|\b(fdopen|freopen|tmpfile|mkstemps?|mkostemps?|creat|popen)\s*\('
pattern+='|\bO_(WRONLY|RDWR|CREAT|APPEND|TRUNC)\b|\bPROT_WRITE\b|_file_sink|\bcopy_file\s*\(|\b(fs|filesystem)::copy\s*\('
allowed='^(storage/atomic_file\.cpp|storage/record_log\.cpp):'

# Prints the offending lines under root $1 (empty when there are none); comment lines do not count.
offenders() {
  (cd "$1" && grep -rnE --include='*.cpp' --include='*.h' --include='*.cc' "$pattern" core dist phases launch storage 2>/dev/null |
     grep -Ev "$allowed" | grep -Ev '^[^:]+:[0-9]+:\s*(//|\*)' || true)
}

planted="$(mktemp -d)"
trap 'rm -rf "$planted"' EXIT
mkdir -p "$planted/phases" "$planted/core" "$planted/dist" "$planted/launch" "$planted/storage"
printf '#include <fstream>\nvoid f() { std::ofstream out("x.txt"); }\n' > "$planted/phases/report.cpp"
printf 'int g() { return ::open("y", O_WRONLY | O_CREAT, 0644); }\n' > "$planted/launch/raw.cpp"
printf '// a comment may say std::ofstream\nvoid h() { FILE* f = fopen("z", "ab"); }\nvoid r() { FILE* f = fopen("z", "rb"); }\n' > "$planted/dist/c.cpp"
found="$(offenders "$planted" | wc -l)"
if [ "$found" -ne 3 ]; then
  echo "FAIL: the check found $found of the 3 planted writes:"; offenders "$planted"; exit 1
fi

bad="$(offenders "$source_dir")"
if [ -n "$bad" ]; then
  echo "FAIL: files opened for writing outside storage/atomic_file.h (use write_file_atomically,"
  echo "AtomicFileWriter, or storage/record_log.h for append-only records):"
  echo "$bad"
  exit 1
fi
writers="$(cd "$source_dir" && grep -rlE --include='*.cpp' --include='*.h' \
  '\b(write_file_atomically|copy_file_atomically|AtomicFileWriter|append_record)\b' core dist phases launch storage | grep -Ev '^storage/(atomic_file|record_log)\.(h|cpp)$' | sort)"
echo "OK: no file is opened for writing outside storage/atomic_file.cpp and storage/record_log.cpp;"
echo "$(echo "$writers" | wc -l) source files write through them:"
echo "$writers" | sed 's/^/  /'
