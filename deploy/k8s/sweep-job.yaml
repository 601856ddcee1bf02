# A c40emu sweep as a Kubernetes Indexed Job: pod i runs shard i of `completions` shards
# (`--shard auto` reads JOB_COMPLETION_INDEX; the count is SHARDS, keep it equal to
# `completions`). The sweep file comes from the ConfigMap `c40emu-sweep` (key sweep.toml:
# `kubectl create configmap c40emu-sweep --from-file=sweep.toml`), the shards go to the
# volume `results` (a PersistentVolumeClaim shared by the pods). When the Job is complete,
# merge them (the same bytes as the unsharded sweep):
#
#   kubectl apply -f deploy/k8s/sweep-job.yaml
#   kubectl wait --for=condition=complete job/c40emu-sweep --timeout=24h
#   # then, in any pod with the volume: c40emu sweep merge /results/shard-* --out /results/merged
#
# The image is any image with the c40emu binary on PATH (e.g. built with `cargo install
# --path .` in a rust image); set it below.
apiVersion: batch/v1
kind: Job
metadata:
  name: c40emu-sweep
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimit: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: c40emu:latest
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
          env:
            - name: SHARDS
              value: "4"
            - name: JOBS
              value: "2"
            - name: SWEEP_SPEC
              value: /config/sweep.toml
            - name: SWEEP_OUT
              value: /results
          command: ["/bin/sh", "-c"]
          args:
            - exec "${C40EMU:-c40emu}" sweep "$SWEEP_SPEC" --shard auto --shard-count "$SHARDS" --jobs "$JOBS" --resume --no-progress --out "$SWEEP_OUT/shard-$JOB_COMPLETION_INDEX"
          volumeMounts:
            - name: config
              mountPath: /config
            - name: results
              mountPath: /results
      volumes:
        - name: config
          configMap:
            name: c40emu-sweep
        - name: results
          persistentVolumeClaim:
            claimName: c40emu-results
