# Sourced by the benchmark scripts (POSIX sh). Prints the CPU model and its SIMD flags, and sets
# ENGINE_ENV to the OpenBLAS kernel choice partasm's engine makes on this CPU
# (model/engine/blas.cpp): "OPENBLAS_CORETYPE=SkylakeX" when the CPU has AVX-512 F, BW, DQ and VL,
# else empty (OpenBLAS's own detection). Nothing here forces a kernel the CPU lacks.
# Use as:  . bench/cpu_kernels.sh;  env $ENGINE_ENV command ...
# PARTASM_CPUINFO names another file to read instead of /proc/cpuinfo (tests, and
# bench/avx2_emulated.sh, which shows it an AVX2-only CPU).
cpuinfo=${PARTASM_CPUINFO:-/proc/cpuinfo}
cpu_model=$(sed -n 's/^model name[[:space:]]*: //p' "$cpuinfo" | head -n 1)
cpu_flags=$(sed -n 's/^flags[[:space:]]*: //p' "$cpuinfo" | head -n 1)
simd=""
for f in sse4_2 avx avx2 fma avx512f avx512bw avx512dq avx512vl avx512_vnni avx512_bf16; do
  case " $cpu_flags " in *" $f "*) simd="$simd $f" ;; esac
done
ENGINE_ENV=""
case " $simd " in
  *" avx512f "*)
    case " $simd " in *" avx512bw "*) case " $simd " in *" avx512dq "*) case " $simd " in *" avx512vl "*)
      ENGINE_ENV="OPENBLAS_CORETYPE=SkylakeX" ;; esac ;; esac ;; esac ;;
esac
# An OPENBLAS_CORETYPE already set by the caller wins, as in the engine.
[ -n "${OPENBLAS_CORETYPE:-}" ] && ENGINE_ENV="OPENBLAS_CORETYPE=$OPENBLAS_CORETYPE"
echo "== cpu: $cpu_model; $(nproc) cores; SIMD:$simd; engine kernels: ${ENGINE_ENV:-OpenBLAS default detection}"
