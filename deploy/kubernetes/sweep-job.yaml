# A soar sweep as a Kubernetes Indexed Job: `completions` pods, pod i runs shard i of the sweep
# (`soar sweep --shard auto --of 4` reads JOB_COMPLETION_INDEX, which the Job controller sets) and
# writes /results/shard-i on a shared volume. Merge with merge-job.yaml once this Job is complete
# (deploy/README.md). Keep `completions` and `--of` equal.
#
# Exit codes (soar --help): 3 is a configuration error (bad scenario, --set, range, shard) and 2 a
# command line soar cannot parse; both are permanent, so the podFailurePolicy fails the index at
# once instead of retrying it. Anything else (1: an output could not be written; a pod evicted
# or killed) is retried up to backoffLimitPerIndex times. Needs Kubernetes 1.33 or newer
# (backoffLimitPerIndex and FailIndex are GA there; beta, on by default, since 1.29).
apiVersion: batch/v1
kind: Job
metadata:
  name: soar-sweep
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  podFailurePolicy:
    rules:
      - action: FailIndex
        onExitCodes:
          containerName: soar
          operator: In
          values: [2, 3]
      # A pod disrupted by the cluster (preemption, node drain) does not count as a failure; the
      # shard's finished cases are on the volume and the retry resumes from them.
      - action: Ignore
        onPodConditions:
          - type: DisruptionTarget
  template:
    spec:
      restartPolicy: Never # required by backoffLimitPerIndex and FailIndex
      containers:
        - name: soar
          # An image with soar on PATH and the workspace's scenarios/ and aircraft-data/ in its
          # working directory: deploy/README.md builds one from deploy/kubernetes/Containerfile.
          image: soar:latest
          env:
            # The same index, from the pod's annotation (downward API), for the folder name.
            - name: SHARD
              valueFrom:
                fieldRef:
                  fieldPath: metadata.annotations['batch.kubernetes.io/job-completion-index']
          args:
            - sweep
            - scenarios/thesis-albatross-uav-log-shear.ron
            - --param
            - wind.reference.speed_mps=6..12:0.5
            - --param
            - initial.airspeed_mps=16..24:1
            - --shard
            - auto
            - --of
            - "4"
            - --jobs
            - "1"
            - --out
            - /results/shard-$(SHARD)
          resources:
            requests:
              cpu: "1"
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: soar-results # ReadWriteMany: every pod writes its own shard folder
